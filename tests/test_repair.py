"""btmc repair (Section V) and btmc explain."""

from __future__ import annotations

import os

from btmc.model import load

from helpers import ROOT, model_path, run_cli, run_json

REPAIR = os.path.join(ROOT, "models", "repair")


def test_door_dashed_repairs_to_the_dotted_placement(capsys, tmp_path):
    out = tmp_path / "fixed.yaml"
    rc, text, err = run_cli(capsys, "repair", model_path("door_dashed"), "-o", out)
    assert rc == 0, err
    fixed = load(str(out))
    assert [str(l) for l in fixed.action("place_object").pre] == ["free_path_to_goal", "object_in_gripper", "near_goal"]
    # the only change: one line of the file
    assert "-    pre: [object_in_gripper, near_goal]" in text
    assert "+    pre: [free_path_to_goal, object_in_gripper, near_goal]" in text
    rc, data = run_json(capsys, "check", out, "--json")
    assert rc == 0 and data["verdict"] == "verified"
    # the repaired model is the paper's dotted one, action by action
    dotted = load(model_path("door_dotted"))
    assert [(a.id, a.pre) for a in fixed.actions] == [(a.id, a.pre) for a in dotted.actions]


def test_fire_alarm_has_no_repair_and_names_the_constraint(capsys):
    rc, data = run_json(capsys, "repair", model_path("fire_alarm"), "--json")
    assert rc == 1 and data["status"] == "none"
    (b,) = data["blockers"]
    assert "near_object -> !in_safe_area" in b and "Move to Object (node 16)" in b
    assert "no reordering removes this conflict" in b


def test_mobile_manipulator_needs_no_repair(capsys):
    rc, out, _ = run_cli(capsys, "repair", model_path("mobile_manipulator"))
    assert rc == 0 and "nothing to repair" in out


def test_achiever_reorder_repairs(capsys, tmp_path):
    for name, first in (("tow_truck", "call_tow"), ("charging", "charge_on_pad")):
        src = os.path.join(REPAIR, name + ".yaml")
        rc, data = run_json(capsys, "check", src, "--json")
        assert rc == 1 and data["checks"]["assumption-2"]["status"] == "fails"
        out = tmp_path / (name + ".yaml")
        rc, data = run_json(capsys, "repair", src, "-o", out, "--json")
        assert rc == 0 and data["status"] == "repaired"
        assert [e["kind"] for e in data["edits"]] == ["achiever-order"]
        assert load(str(out)).actions[0].id == first
        rc, data = run_json(capsys, "check", out, "--json")
        assert rc == 0 and data["verdict"] == "verified"


def test_reorder_only_cannot_fix_door_dashed(capsys):
    rc, data = run_json(capsys, "repair", model_path("door_dashed"), "--reorder-only", "--json")
    assert rc in (1, 3) and data["status"] in ("none", "unknown")


def test_search_bound_gives_unknown(capsys):
    rc, data = run_json(capsys, "repair", model_path("door_dashed"), "--max-checks", "1", "--json")
    assert rc == 3 and data["status"] == "unknown"


def test_explain_acc_provenance(capsys):
    rc, data = run_json(capsys, "explain", model_path("door_dashed"), "36", "--json")
    assert rc == 0
    assert data["action"] == "drop_object" and data["preconditions"] == ["object_in_gripper"]
    assert [(a["literal"], a["sequence"], a["sibling"]) for a in data["acc"]] == [
        ("in_safe_area", 0, 1), ("object_in_gripper", 8, 9)]
    assert "the preconditions of Place Object" in data["acc"][1]["from"]
    assert data["checks"]["objective-acc"]["status"] == "fails"
    assert data["checks"]["acc-invariance"]["status"] == "fails"
    assert data["checks"]["deadlock"]["status"] == "holds"
    assert [p["node"] for p in data["path"]][:3] == [0, 6, 8] and data["path"][-1]["node"] == 36


def test_explain_text_and_errors(capsys):
    rc, out, _ = run_cli(capsys, "explain", model_path("mobile_manipulator"), "22")
    assert rc == 0 and "Object in Gripper  <- the preconditions of Place Object" in out
    rc, out, err = run_cli(capsys, "explain", model_path("mobile_manipulator"), "21")
    assert rc == 2 and "node 21 is a condition" in err and out == ""
    rc, out, err = run_cli(capsys, "explain", model_path("mobile_manipulator"), "99")
    assert rc == 2 and "does not exist" in err


def test_explain_dead_node(capsys):
    rc, data = run_json(capsys, "explain", model_path("door_dotted"), "53", "--json")
    assert rc == 0 and data["dead"] is True
