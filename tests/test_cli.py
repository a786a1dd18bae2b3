"""The CLI of the foundation: tree / acc / andor, text, JSON and DOT; exit statuses."""

from __future__ import annotations

import json

import pytest

from helpers import model_path, run_cli, run_json, run_subprocess


def test_tree_json_shape(capsys):
    rc, data = run_json(capsys, "tree", model_path("mobile_manipulator"), "--json")
    assert rc == 0 and data["root"] == 0
    n16 = data["nodes"][16]
    assert n16 == {"id": 16, "kind": "action", "label": "Move to Object", "children": [],
                   "action": "move_to_object"}
    assert data["nodes"][13]["literal"] == "near_object"
    assert {n["kind"] for n in data["nodes"]} == {"sequence", "fallback", "condition", "action"}


def test_tree_text_has_dfs_numbers_kinds_and_labels(capsys):
    rc, out, err = run_cli(capsys, "tree", model_path("mobile_manipulator"))
    assert rc == 0 and err == ""
    lines = out.splitlines()
    assert lines[0].split() == ["0", "[->]", "Sequence"]
    assert lines[16].strip().startswith("16") and "[ ] Move to Object" in lines[16]
    assert "[?] PPA Near Object" in lines[12] and "( ) Near Object" in lines[13]


def test_tree_dot(capsys):
    rc, out, _ = run_cli(capsys, "tree", model_path("fire_alarm"), "--format", "dot")
    assert rc == 0
    assert out.startswith('digraph "fire-alarm" {') and out.rstrip().endswith("}")
    assert 'n16 [label="Move to Object", shape="box"' in out
    assert "n14 -> n16;" in out
    assert out.count(" -> ") == 31


def test_acc_json(capsys):
    rc, data = run_json(capsys, "acc", model_path("mobile_manipulator"), "--json")
    assert rc == 0
    row = [r for r in data["actions"] if r["node"] == 22][0]
    assert row == {"node": 22, "action": "move_to_goal", "label": "Move to Goal", "post": ["near_goal"],
                   "acc": ["in_safe_area", "object_in_gripper"]}


def test_acc_text_is_table_iii(capsys):
    rc, out, _ = run_cli(capsys, "acc", model_path("mobile_manipulator"))
    assert rc == 0
    line = [l for l in out.splitlines() if "Move to Goal" in l][0]
    assert line.split()[0] == "22" and line.endswith("In Safe Area AND Object in Gripper")


def test_negative_literal_json(capsys):
    rc, data = run_json(capsys, "acc", model_path("exclusive_goals"), "--json")
    assert [r["post"] for r in data["actions"]] == [["in_safe_area"], ["!in_safe_area"]]
    assert data["actions"][1]["acc"] == ["in_safe_area"]


def test_console_script_entry_point():
    r = run_subprocess("tree", model_path("exclusive_goals"), "--json")
    assert r.returncode == 0 and json.loads(r.stdout)["root"] == 0 and r.stderr == ""


@pytest.mark.parametrize("argv", [[], ["frobnicate"], ["tree"], ["check", "--timeout", "-1", "x.yaml"]])
def test_usage_errors_exit_2_one_line(capsys, argv):
    rc, out, err = run_cli(capsys, *argv)
    assert rc == 2 and out == ""
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err


def test_missing_file_is_an_input_error(capsys, tmp_path):
    rc, out, err = run_cli(capsys, "tree", tmp_path / "nope.yaml")
    assert rc == 2 and out == ""
    assert err.startswith(str(tmp_path / "nope.yaml") + ":1: key '<file>': cannot read the file")
