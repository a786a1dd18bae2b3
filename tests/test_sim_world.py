"""The pick_place world: conditions are honest predicates on the continuous
state (segment queries against walls and door, regions, joints)."""

from __future__ import annotations

import os
import random

import pytest

from btmc.model import load
from btmc.sim import binding

MODELS = os.path.join(os.path.dirname(__file__), "..", "models")


def setup(name: str, **config):
    b = binding.read(load(os.path.join(MODELS, name + ".yaml")))
    w = b.make_world()
    base = w.default_config()
    base.update(config)
    w.configure(base)
    return b, w


def measured(b, w) -> set:
    return {c for c, v in zip(b.model.conditions, b.measure_values(w)) if v}


def test_closed_door_blocks_the_path_to_the_goal_and_open_door_frees_it():
    b, w = setup("door_dotted", robot=[5.0, 1.5, 0.0], door="closed")
    assert "free_path_to_goal" not in measured(b, w)
    assert w.plan(w.robot_pos, w.goal) is None
    w.set_door(False)
    assert "free_path_to_goal" in measured(b, w)
    path = w.plan(w.robot_pos, w.goal)
    assert path[-1] == w.goal and any(abs(p[0] - w.wall_x) < 1.0 for p in path[:-1])  # via the doorway


def test_near_needs_line_of_sight_so_near_implies_free_path():
    # 0.9 m from the goal but on the other side of the wall: not near
    b, w = setup("mobile_manipulator", robot=[8.6, 1.2, 0.0])
    w.goal = (9.4, 1.2)
    assert "near_goal" not in measured(b, w)


def test_held_object_and_gripper():
    b, w = setup("door_dashed", robot=[5.0, 4.0, 0.0], object="held")
    s = measured(b, w)
    assert {"object_in_gripper", "near_object", "free_path_to_object"} <= s
    assert "empty_gripper" not in s
    w.release()
    s = measured(b, w)
    assert "empty_gripper" in s and "object_in_gripper" not in s and "near_object" in s


def test_safe_area_and_burning_building():
    b, w = setup("fire_alarm", robot=[3.0, 4.0, 0.0])
    assert "in_safe_area" in measured(b, w)
    w.place_robot(4.0, 4.0)                    # inside the burning building
    assert "in_safe_area" not in measured(b, w)
    assert "free_path_to_safe_area" in measured(b, w)
    q = w.nearest_safe(w.robot_pos)
    assert w.is_safe(q) and q[0] < 3.5        # out through the nearest wall of the building


def test_sampled_configurations_measure_inside_the_domain():
    """Every sampled start of the mobile manipulator satisfies D: the
    predicates respect the model's constraints by construction."""
    from btmc.backchain import build
    from btmc.semantics import Semantics
    b, w = setup("mobile_manipulator")
    sem = Semantics(build(b.model))
    rng = random.Random(5)
    for _ in range(300):
        w.configure(w.sample(rng))
        assert sem.in_domain(b.measure(w))


def test_grasp_controller_attaches_a_joint_within_its_duration():
    from btmc.sim.worlds.pick_place import Grasp
    b, w = setup("mobile_manipulator", robot=[4.5, 4.0, 3.0], object=[5.2, 4.0])
    assert w.grip is None
    ctrl = Grasp(w)
    ticks = 0
    while w.grip is None and ticks < 10:
        ctrl.on_tick(w)
        for _ in range(b.substeps):
            ctrl.on_substep(w, b.dt / b.substeps)
            w.step(b.dt / b.substeps)
        ticks += 1
    assert w.grip is not None and ticks <= b.model.action("grasp_object").duration
    assert w.grip in list(w.space.constraints)


@pytest.mark.parametrize("event, config, expect", [
    ("slip", {"object": "held"}, True),
    ("slip", {}, False),
    ("close_door", {"robot": [5.0, 4.0, 0.0], "door": "open"}, True),
    ("close_door", {"robot": [10.0, 4.0, 0.0], "door": "open"}, False),   # robot in the goal room
])
def test_events_apply_only_where_they_make_sense(event, config, expect):
    b, w = setup("mobile_manipulator", **config)
    fn = {"slip": "object_slips", "close_door": "path_to_goal_blocked"}[event]
    assert b.apply(fn, w) is expect
