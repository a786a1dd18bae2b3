"""``btmc replay``: counterexamples of the abstraction shown in the continuous
world (issue 5, Expected).  The fixtures in tests/fixtures/traces are
hand-built in docs/trace-format.md and validated against the explicit
semantics, so replay does not depend on how a trace was produced."""

from __future__ import annotations

import json
import os

import pytest
from PIL import Image

from btmc.backchain import build
from btmc.cli import main
from btmc.model import load
from btmc.sim.replay import cycle_pattern, episodes, repeats
from btmc.trace import load as load_trace, validate

HERE = os.path.dirname(__file__)
MODELS = os.path.normpath(os.path.join(HERE, "..", "models"))
TRACES = os.path.join(HERE, "fixtures", "traces")
_A = ["in_safe_area", "free_path_to_safe_area", "free_path_to_object", "free_path_to_goal"]
_B = ["free_path_to_safe_area", "free_path_to_object", "free_path_to_goal"]
_D0 = ["in_safe_area", "free_path_to_safe_area", "near_object", "free_path_to_object", "empty_gripper"]
_D1 = ["in_safe_area", "free_path_to_safe_area", "object_in_gripper", "near_object", "free_path_to_object"]
_U = ["free_path_to_object", "free_path_to_goal"]          # the tick reads In Safe Area, Free path to it
# name -> (model, kind, check, [(true conditions, counter, step)], cycle_start, violated, message);
# regenerate with: PYTHONPATH=. python tests/test_sim_replay.py
SPECS = {
    "fire_alarm_lasso": ("fire_alarm", "lasso", "convergence",
                         [(_A, 0, "continue"), (_B, 0, "complete")], 0, [],
                         "a lasso: Move to Object (node 16) and Move to Safe Area (node 5) repeat forever"),
    "fire_alarm_acc": ("fire_alarm", "acc-violation", "acc-invariance",
                       [(_A, 0, "continue"), (_B, 0, None)], None, ["in_safe_area"],
                       "Move to Object (node 16) breaks its ACC In Safe Area"),
    "door_dashed_lasso": ("door_dashed", "lasso", "convergence",
                          [(_D0, 0, "complete"), (_D1, 0, "complete")], 0, [],
                          "a lasso: Grasp Object (node 17) and Drop Object in Gripper (node 36) "
                          "repeat forever"),
    "mobile_manipulator_overrun": ("mobile_manipulator", "overrun", "convergence",
                                   [(_A, 0, "continue"), (_A, 1, "continue"), (_A, 2, None)], None, [],
                                   "synthetic: Move to Object (node 16) runs and S0 is not reached "
                                   "(not a real counterexample: for tests of 'not reproduced')"),
    "mobile_manipulator_unrealisable": ("mobile_manipulator", "absorbed", "convergence",
                                        [(_U, 0, None)], None, [],
                                        "synthetic: outside the safe area with no free path to it, "
                                        "which the pick_place world cannot realise"),
}
# the shapes `btmc check --trace-out` writes: conditions the tick never reads
# take the values of a minimal state (In Safe Area without a Free path to it)
SPECS["door_dashed_lasso_unread"] = (
    "door_dashed", "lasso", "convergence",
    [(["in_safe_area", "object_in_gripper", "near_object", "free_path_to_object"], 0, "complete"),
     (["in_safe_area", "near_object", "free_path_to_object", "empty_gripper"], 0, "complete")], 0, [],
    "a lasso: Drop Object in Gripper (node 36) and Grasp Object (node 17) repeat forever")
SPECS["fire_alarm_absorbed"] = (
    "fire_alarm", "absorbed", "convergence",
    [(["in_safe_area", "free_path_to_object", "free_path_to_goal"], 0, "continue"),
     (["free_path_to_object", "free_path_to_goal"], 0, None)], None, [],
    "absorbed in F0: out of the safe area with no free path back")
FIXTURES = {name: spec[0] for name, spec in SPECS.items()}


def build_fixture(name: str) -> str:
    """The fixture's JSON text, built from its spec on the current model."""
    from btmc.semantics import Semantics
    from btmc.trace import Step, Trace, dumps
    mname, kind, check, steps, cycle, violated, message = SPECS[name]
    m = load(model(mname))
    tree = build(m)
    sem = Semantics(tree)
    trace = Trace(kind, [Step(sem.state(s), c, st) for s, c, st in steps], check, cycle, violated, message)
    assert validate(trace, tree) == []
    text = dumps(trace, tree)
    return text.replace(json.dumps(model(mname)), json.dumps("models/%s.yaml" % mname))


def _json(path):
    with open(path) as fh:
        return json.load(fh)


def model(name):
    return os.path.join(MODELS, name + ".yaml")


def trace(name):
    return os.path.join(TRACES, name + ".json")


@pytest.mark.parametrize("name", sorted(FIXTURES))
def test_fixtures_are_runs_of_their_models(name):
    tree = build(load(model(FIXTURES[name])))
    assert validate(load_trace(trace(name), tree), tree) == []


@pytest.mark.parametrize("name", sorted(FIXTURES))
def test_fixture_files_match_their_specs(name):
    """The fixture files are what SPECS builds (the model's hash aside)."""
    strip = lambda d: {k: v for k, v in d.items() if k != "model_sha256"}
    assert strip(json.loads(build_fixture(name))) == strip(_json(trace(name)))


def test_fixture_lassos_cycle_through_the_papers_actions():
    tree = build(load(model("fire_alarm")))
    t = load_trace(trace("fire_alarm_lasso"), tree)
    nodes = [_json(trace("fire_alarm_lasso"))["steps"][i]["node"] for i in range(len(t.steps))]
    assert sorted(cycle_pattern(nodes, [s.step for s in t.steps], t.cycle_start)) == [5, 16]
    d = _json(trace("door_dashed_lasso"))
    assert sorted({s["label"] for s in d["steps"]}) == ["Drop Object in Gripper", "Grasp Object"]
    assert {s["node"] for s in d["steps"]} == {17, 36}


def _switches(steps, a, b) -> int:
    nodes = [s["node"] for s in steps if s["node"] is not None]
    return sum(1 for x, y in zip(nodes, nodes[1:]) if {x, y} == {a, b})


def test_fire_alarm_replays_as_chattering_on_the_safe_area_boundary(tmp_path, capsys):
    """Section IV-A: leaving the safe area for the object, the robot
    immediately switches back; it chatters on the building's boundary."""
    out = tmp_path / "fire"
    assert main(["replay", model("fire_alarm"), trace("fire_alarm_lasso"), "--out", str(out)]) == 0
    stdout = capsys.readouterr().out
    assert stdout.splitlines()[0] == "confirmed"
    assert "Move to Object (node 16) / Move to Safe Area (node 5)" in stdout
    data = json.loads((out / "trace.json").read_text())
    steps = data["steps"]
    assert data["simulation"]["replay"]["verdict"] == "confirmed"
    assert data["simulation"]["replay"]["repeats"] >= 3
    assert all(s["status"] != "success" for s in steps)
    assert _switches(steps, 5, 16) >= 5
    # the oscillation is on the boundary of the burning building (x = 3.5 or 7.5, y in [2, 6])
    building = (3.5, 2.0, 7.5, 6.0)
    inside = [building[0] <= s["world"]["robot"][0] <= building[2] and
              building[1] <= s["world"]["robot"][1] <= building[3] for s in steps[5:]]
    crossings = sum(1 for x, y in zip(inside, inside[1:]) if x != y)
    assert crossings >= 5
    dists = [min(abs(s["world"]["robot"][0] - building[0]), abs(s["world"]["robot"][0] - building[2]),
                 abs(s["world"]["robot"][1] - building[1]), abs(s["world"]["robot"][1] - building[3]))
             for s in steps[10:]]
    assert max(dists) < 1.5                      # it stays at the boundary
    with Image.open(out / "trajectory.png") as png, Image.open(out / "run.gif") as gif:
        assert png.format == "PNG" and gif.n_frames > 10


def test_door_dashed_replays_as_a_drop_grasp_loop(tmp_path, capsys):
    """Fig. 10, dashed placement: with the door closed the robot grasps the
    object and drops it again, forever (Table IV's conflict)."""
    out = tmp_path / "door"
    assert main(["replay", model("door_dashed"), trace("door_dashed_lasso"), "--out", str(out),
                 "--no-gif"]) == 0
    stdout = capsys.readouterr().out
    assert stdout.splitlines()[0] == "confirmed"
    data = json.loads((out / "trace.json").read_text())
    steps = data["steps"]
    assert steps[0]["world"]["door"] == "closed"
    assert _switches(steps, 17, 36) >= 6
    assert {s["node"] for s in steps[1:]} <= {17, 36}
    assert all(s["status"] != "success" for s in steps)
    assert not (out / "run.gif").exists()


def test_acc_violation_is_measured(capsys):
    assert main(["replay", model("fire_alarm"), trace("fire_alarm_acc")]) == 0
    out = capsys.readouterr().out
    assert out.splitlines()[0] == "confirmed"
    assert "In Safe Area is measured false" in out


def test_not_reproduced_shows_both_sequences(tmp_path, capsys):
    out = tmp_path / "mm"
    assert main(["replay", model("mobile_manipulator"), trace("mobile_manipulator_overrun"),
                 "--out", str(out), "--no-gif"]) == 1
    lines = capsys.readouterr().out.splitlines()
    assert lines[0] == "not reproduced"
    assert "reaches S0" in lines[1]
    header = next(i for i, l in enumerate(lines) if l.startswith("tick"))
    assert "abstract (trace)" in lines[header] and "measured (simulation)" in lines[header]
    assert lines[header + 1].split()[1:4] == ["Move", "to", "Object"]
    assert any("SUCCESS" in l for l in lines[header:])
    assert json.loads((out / "trace.json").read_text())["simulation"]["replay"]["verdict"] == "not reproduced"


def test_unrealisable_start_is_an_input_error(tmp_path, capsys):
    out = tmp_path / "x"
    assert main(["replay", model("mobile_manipulator"), trace("mobile_manipulator_unrealisable"),
                 "--tries", "2000", "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1
    assert "mobile_manipulator_unrealisable.json:10: key 'initial': no configuration" in err[0]
    assert "after 2000 seeded samples" in err[0]
    assert err[0].endswith("the closest differs on: Free path to Safe Area exists")
    assert not out.exists()


def test_trace_of_another_model_is_rejected(capsys):
    assert main(["replay", model("mobile_manipulator"), trace("door_dashed_lasso")]) == 2
    err = capsys.readouterr().err.strip()
    assert "unknown condition 'empty_gripper'" in err or "not a run of" in err


def test_replay_is_deterministic(tmp_path, capsys):
    for i in range(2):
        assert main(["replay", model("door_dashed"), trace("door_dashed_lasso"), "--seed", "4",
                     "--out", str(tmp_path / str(i)), "--no-gif"]) == 0
    assert (tmp_path / "0" / "trace.json").read_bytes() == (tmp_path / "1" / "trace.json").read_bytes()


def test_unread_conditions_may_differ_at_the_start(capsys):
    """In Safe Area with no Free path to it cannot be measured (the robot is
    there), but the tick never reads that condition along this lasso: the
    start agrees on all it reads, and the loop is confirmed."""
    assert main(["replay", model("door_dashed"), trace("door_dashed_lasso_unread"), "--no-gif"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0] == "confirmed"
    assert "differs on: Free path to Safe Area exists)" in lines[2]


def test_read_mask_is_what_the_tick_reads():
    from btmc.semantics import Semantics
    from btmc.sim.replay import read_mask
    tree = build(load(model("fire_alarm")))
    sem = Semantics(tree)
    idx = tree.model.index
    inside = read_mask(tree, [sem.state(["in_safe_area", "free_path_to_object"])])
    assert inside >> idx["in_safe_area"] & 1 and inside >> idx["free_path_to_object"] & 1
    assert not inside >> idx["free_path_to_safe_area"] & 1        # never read inside the safe area
    assert not inside >> idx["agent_nearby"] & 1                   # the second option is not reached
    outside = read_mask(tree, [sem.state(["free_path_to_object"])])
    assert outside == (1 << idx["in_safe_area"]) | (1 << idx["free_path_to_safe_area"])


def test_absorption_the_world_cannot_show_is_not_reproduced(capsys):
    """The abstraction allows leaving the safe area with no path back (F0);
    in the world a path back always exists: not reproduced."""
    assert main(["replay", model("fire_alarm"), trace("fire_alarm_absorbed"), "--no-gif"]) == 1
    lines = capsys.readouterr().out.splitlines()
    assert lines[0] == "not reproduced" and "does not end in F0" in lines[1]


@pytest.mark.parametrize("name, pair", [("fire_alarm", {5, 16}), ("door_dashed", {17, 36})])
def test_the_engines_lasso_replays_as_confirmed(name, pair, tmp_path, capsys):
    """End to end: `btmc check --trace-out` (the lead's engine) writes the
    lasso; replaying it in the continuous world confirms it."""
    out = tmp_path / "ce"
    main(["check", model(name), "--trace-out", str(out)])
    capsys.readouterr()
    lassos = sorted(out.glob("*lasso*.json")) if out.exists() else []
    if not lassos:
        pytest.skip("btmc check --trace-out wrote no lasso (engine not available)")
    assert main(["replay", model(name), str(lassos[0]), "--no-gif"]) == 0
    stdout = capsys.readouterr().out
    assert stdout.splitlines()[0] == "confirmed"
    assert all("(node %d)" % n in stdout.splitlines()[1] for n in pair)


def test_episodes_and_repeats():
    assert episodes([1, 1, 2, 2, 2, 1], ["continue", "complete", "continue", "continue", "complete",
                                         None]) == [1, 2, 1]
    assert episodes([3, 3], ["complete", "complete"]) == [3, 3]          # two completions
    assert repeats([7, 1, 2, 1, 2, 1, 2, 9], [2, 1], 3) == 3            # a rotation counts
    assert repeats([1, 2, 1, 3, 1, 2], [1, 2], 3) == 1
    assert cycle_pattern([5, 16, 16], ["complete", "continue", "continue"], 1) == [16]


if __name__ == "__main__":
    for fixture in SPECS:
        with open(trace(fixture), "w", encoding="utf-8") as fh:
            fh.write(build_fixture(fixture))
        print("wrote", trace(fixture))
