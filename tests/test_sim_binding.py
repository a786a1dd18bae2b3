"""The ``simulation:`` binding (btmc/sim/binding.py, docs/simulation.md): every
shipped model binds, and every mistake is one line ``FILE:LINE: key ...``
with exit 2 and nothing written."""

from __future__ import annotations

import os
import re

import pytest

from btmc.cli import main
from btmc.errors import InputError
from btmc.model import load
from btmc.sim import binding, worlds

MODELS = os.path.join(os.path.dirname(__file__), "..", "models")
BOUND_MODELS = ["mobile_manipulator", "fire_alarm", "door_dashed", "door_dotted"]


def model_path(name: str) -> str:
    return os.path.normpath(os.path.join(MODELS, name + ".yaml"))


@pytest.mark.parametrize("name", BOUND_MODELS)
def test_shipped_models_bind_every_condition_and_action(name):
    m = load(model_path(name))
    b = binding.read(m)
    assert b.world_name == "pick_place"
    assert [c.id for c in b.conditions] == list(m.conditions)
    assert set(b.actions) == {a.id for a in m.actions}
    assert set(b.disturbances) == {d.id for d in m.disturbances}
    assert b.dt == 1.0 and b.substeps == 20


def test_worlds_are_found_by_module_name():
    assert "pick_place" in worlds.names()
    with pytest.raises(KeyError):
        worlds.get("../etc")


def _with_simulation(tmp_path, replace: tuple[str, str] | None = None, sim: str | None = None) -> str:
    """mobile_manipulator.yaml with its simulation section edited."""
    with open(model_path("mobile_manipulator")) as fh:
        text = fh.read()
    if sim is not None:
        text = text[:text.index("simulation:")] + sim
    if replace is not None:
        assert replace[0] in text
        text = text.replace(replace[0], replace[1], 1)
    p = tmp_path / "m.yaml"
    p.write_text(text)
    return str(p)


def _line_of(path: str, needle: str) -> int:
    with open(path) as fh:
        for n, line in enumerate(fh, 1):
            if needle in line:
                return n
    raise AssertionError(needle)


def _error(path: str) -> InputError:
    with pytest.raises(InputError) as exc:
        binding.read(load(path))
    return exc.value


def test_model_without_simulation_section():
    err = _error(model_path("exclusive_goals"))
    assert (err.line, err.key) == (1, "simulation")
    assert "no simulation: section" in err.message


def test_unknown_world_names_the_line(tmp_path):
    p = _with_simulation(tmp_path, ("world: pick_place", "world: kitchen"))
    err = _error(p)
    assert (err.line, err.key) == (_line_of(p, "world: kitchen"), "simulation.world")
    assert "unknown world 'kitchen'" in err.message and "pick_place" in err.message


def test_unknown_predicate_names_line_and_alternatives(tmp_path):
    p = _with_simulation(tmp_path, ("object_in_gripper: holding", "object_in_gripper: gripping"))
    err = _error(p)
    assert err.line == _line_of(p, "object_in_gripper: gripping")
    assert err.key == "simulation.conditions.object_in_gripper"
    assert "no predicate 'gripping'" in err.message and "holding" in err.message


def test_missing_condition_binding(tmp_path):
    p = _with_simulation(tmp_path, ("    robot_has_money: has_money\n", ""))
    err = _error(p)
    assert err.key == "simulation.conditions"
    assert "missing: robot_has_money" in err.message


def test_binding_an_id_the_model_does_not_have(tmp_path):
    p = _with_simulation(tmp_path, ("    do_task: do_task\n", "    do_task: do_task\n    fly: drop\n"))
    err = _error(p)
    assert (err.line, err.key) == (_line_of(p, "fly: drop"), "simulation.actions.fly")


def test_bad_argument_value_and_unknown_argument(tmp_path):
    p = _with_simulation(tmp_path, ("target: object, within: 1.0", "target: object, within: -1"))
    err = _error(p)
    assert err.key == "simulation.conditions.near_object.within"
    assert "positive number" in err.message
    p = _with_simulation(tmp_path, ("target: object, within: 1.0", "target: object, radius: 1.0"))
    err = _error(p)
    assert err.key == "simulation.conditions.near_object.radius"
    assert "unknown argument" in err.message


def test_required_argument(tmp_path):
    p = _with_simulation(tmp_path, ("{use: go_to, target: object}", "{use: go_to}"))
    err = _error(p)
    assert err.key == "simulation.actions.move_to_object"
    assert "'target' is required" in err.message


def test_unknown_simulation_key_and_bad_dt(tmp_path):
    p = _with_simulation(tmp_path, ("  substeps: 20\n", "  substeps: 20\n  speed: 3\n"))
    err = _error(p)
    assert (err.line, err.key) == (_line_of(p, "  speed: 3"), "simulation.speed")
    p = _with_simulation(tmp_path, ("dt: 1.0 ", "dt: 0 "))
    assert _error(p).key == "simulation.dt"


def test_layout_checked_by_the_world(tmp_path):
    p = _with_simulation(tmp_path, ("layout: {door: open}", "layout: {door: open, goal: [30, 4]}"))
    err = _error(p)
    assert err.key == "simulation.layout.goal"
    assert "not inside" in err.message


def test_cli_input_error_is_one_line_and_writes_nothing(tmp_path, capsys):
    p = _with_simulation(tmp_path, ("object_in_gripper: holding", "object_in_gripper: gripping"))
    out = tmp_path / "out"
    assert main(["simulate", p, "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1
    assert re.match(r"^.*m\.yaml:\d+: key 'simulation\.conditions\.object_in_gripper': ", err[0])
    assert not out.exists()


@pytest.mark.parametrize("argv, needle", [
    (["--start", "robt=1,2"], "unknown key 'robt'"),
    (["--start", "robot=1"], "robot=1: expected"),
    (["--start", "robot=99,2"], "outside the"),
    (["--disturb", "object_slips"], "expected ID@TIME"),
    (["--disturb", "object_slips@-1"], "TIME must be"),
    (["--disturb", "meteor@3"], "declares no disturbance 'meteor'"),
])
def test_cli_bad_arguments(tmp_path, capsys, argv, needle):
    out = tmp_path / "out"
    assert main(["simulate", model_path("mobile_manipulator"), "--out", str(out)] + argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and needle in err[0]
    assert not out.exists()
