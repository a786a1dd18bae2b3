"""The closed loop (btmc/sim/loop.py) and ``btmc simulate``: convergence of
the mobile manipulator, disturbance rejection, determinism, the trace."""

from __future__ import annotations

import json
import os

import pytest
from PIL import Image

from btmc.backchain import build
from btmc.cli import main
from btmc.model import load
from btmc.sim import binding
from btmc.sim.loop import Loop
from btmc.sim.replay import random_start
from btmc.trace import from_json, validate

MODELS = os.path.join(os.path.dirname(__file__), "..", "models")
MM = os.path.normpath(os.path.join(MODELS, "mobile_manipulator.yaml"))


@pytest.fixture(scope="module")
def mm():
    model = load(MM)
    tree = build(model)
    return model, tree, binding.read(model)


def test_btmc_simulate_mobile_manipulator_converges_from_20_seeds(capsys):
    """Issue 5, Expected: ``btmc simulate models/mobile_manipulator.yaml``
    from 20 seeds exits 0 (S0 reached within the bound) every time."""
    for seed in range(20):
        assert main(["simulate", MM, "--seed", str(seed)]) == 0, seed
        assert "S0 reached at tick" in capsys.readouterr().out


def test_mobile_manipulator_runs_are_runs_of_the_abstraction(mm):
    """Theorem 1 in the continuous world: from 20 seeded starts in the
    And-Or region the robot reaches S0 within sum tau ticks, and every
    measured step is a step of the abstract model (frame, durations)."""
    model, tree, b = mm
    loop = Loop(b, tree)
    for seed in range(20):
        world = b.make_world()
        world.configure(random_start(b, tree, seed))
        run = loop.run(world, tree.sum_tau, record=False)
        assert run.outcome == "success", seed
        assert run.control_ticks() <= tree.sum_tau
        trace = run.to_trace("")
        trace.steps = [s.__class__(s.state, s.counter, s.step, s.disturbance, None) for s in trace.steps]
        assert validate(trace, tree) == [], seed


def test_ticks_use_the_checkers_tick(mm):
    """The node recorded per tick is what btmc.tree.tick selects on the
    measured state."""
    from btmc.tree import tick
    model, tree, b = mm
    world = b.make_world()
    world.configure(random_start(b, tree, 3))
    run = Loop(b, tree).run(world, tree.sum_tau, record=False)
    for t in run.ticks:
        assert tick(tree, t.state) == (t.status, t.node)


def test_simulate_writes_trace_png_gif_and_exits_0(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["simulate", MM, "--seed", "2", "--out", str(out)]) == 0
    stdout = capsys.readouterr().out
    assert stdout.startswith("mobile-manipulator: S0 reached at tick")
    data = json.loads((out / "trace.json").read_text())
    assert data["format"] == "btmc-trace" and data["kind"] == "simulation" and data["check"] == "simulate"
    assert data["steps"][-1]["status"] == "success" and data["steps"][-1]["step"] is None
    assert data["simulation"]["outcome"] == "success" and data["simulation"]["seed"] == 2
    assert all("world" in s and "robot" in s["world"] for s in data["steps"])
    tree = build(load(MM))
    assert validate(from_json(data, tree), tree) == []
    with Image.open(out / "trajectory.png") as png, Image.open(out / "run.gif") as gif:
        assert png.format == "PNG" and png.size[0] > 600
        assert gif.format == "GIF" and gif.n_frames > len(data["steps"])


def test_same_seed_same_bytes(tmp_path, capsys):
    outs = []
    for i in range(2):
        out = tmp_path / ("run%d" % i)
        assert main(["simulate", MM, "--seed", "11", "--disturb", "object_slips@4", "--out", str(out),
                     "--no-gif"]) == 0
        outs.append(out)
    for name in ("trace.json", "trajectory.png"):
        assert (outs[0] / name).read_bytes() == (outs[1] / name).read_bytes(), name
    other = tmp_path / "other"
    main(["simulate", MM, "--seed", "12", "--out", str(other), "--no-gif"])
    assert (other / "trace.json").read_bytes() != (outs[0] / "trace.json").read_bytes()


def test_object_slips_and_the_robot_grasps_again(tmp_path, capsys):
    """Task-level disturbance rejection (Section I): the object falls out of
    the gripper on the way to the goal; the tree switches to Grasp Object,
    then Move to Goal again, and still reaches S0."""
    out = tmp_path / "slip"
    assert main(["simulate", MM, "--seed", "2", "--disturb", "object_slips@10", "--out", str(out),
                 "--no-gif"]) == 0
    data = json.loads((out / "trace.json").read_text())
    steps = data["steps"]
    i = next(i for i, s in enumerate(steps) if s["step"] == "disturbance")
    assert steps[i]["disturbance"] == "object_slips" and steps[i]["world"]["held"]
    assert steps[i + 1]["world"]["held"] is False and steps[i + 1]["world"]["t"] == steps[i]["world"]["t"]
    assert "object_in_gripper" in steps[i]["state"] and "object_in_gripper" not in steps[i + 1]["state"]
    assert steps[i + 1]["action"] == "grasp_object"
    after = [s["action"] for s in steps[i + 1:]]
    assert after.index("move_to_goal") > 0 and steps[-1]["status"] == "success"
    assert data["simulation"]["applied"] == [{"id": "object_slips", "tick": i}]
    tree = build(load(MM))
    assert validate(from_json(data, tree), tree) == []


def test_start_option_and_bound(tmp_path, capsys):
    """--start sets the configuration; a closed door with nobody to pay is
    outside the region of attraction: F0, exit 1."""
    assert main(["simulate", MM, "--start", "robot=3,2", "--start", "object=held",
                 "--start", "door=closed", "--start", "agent=absent"]) == 1
    captured = capsys.readouterr()
    assert "F0" in captured.out and "outside D and the And-Or region" in captured.err


def test_door_dashed_does_not_converge_with_the_door_closed(capsys):
    path = os.path.normpath(os.path.join(MODELS, "door_dashed.yaml"))
    assert main(["simulate", path, "--start", "robot=4,4", "--start", "door=closed"]) == 1
    out = capsys.readouterr().out
    assert "S0 not reached within the bound of 126 ticks" in out
    assert "Drop Object in Gripper (36)" in out


def test_blocked_path_is_rejected_by_paying_the_agent(tmp_path, capsys):
    """Fig. 5's second option: the door to the goal room closes
    (path_to_goal_blocked) while the robot carries the object; with the
    agent nearby and money it pays, and the agent's drone delivers within
    Pay Agent's duration."""
    out = tmp_path / "pay"
    assert main(["simulate", MM, "--start", "robot=5,2", "--start", "object=held", "--start", "agent=present",
                 "--start", "money=yes", "--disturb", "path_to_goal_blocked@1", "--out", str(out),
                 "--no-gif"]) == 0
    steps = json.loads((out / "trace.json").read_text())["steps"]
    i = next(i for i, s in enumerate(steps) if s["step"] == "disturbance")
    assert "free_path_to_goal" not in steps[i + 1]["state"]
    pay = [s for s in steps[i + 1:] if s["action"] == "pay_agent"]
    assert pay and len(pay) <= load(MM).action("pay_agent").duration
    assert steps[-1]["status"] == "success" and steps[-1]["world"]["money"] == 0
    assert steps[-1]["world"]["door"] == "closed"
