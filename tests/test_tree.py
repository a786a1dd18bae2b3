"""Algorithm 1 (Fig. 5), the tick (Table I) and Lemma 3."""

from __future__ import annotations

from hypothesis import HealthCheck, given, settings

from btmc import analysis, backchain
from btmc.errors import ResourceLimit
from btmc.formula import Lit
from btmc.semantics import Semantics, bit_predicate
from btmc.tree import FAILURE, RUNNING, SUCCESS, tick

from helpers import tree_of
from modelgen import models

# Figure 5, node by node: (DFS number, kind, label, parent)
FIG5 = [
    (0, "sequence", "Sequence", -1),
    (1, "fallback", "PPA In Safe Area", 0),
    (2, "condition", "In Safe Area", 1),
    (3, "sequence", "Sequence", 1),
    (4, "condition", "Free path to Safe Area exists", 3),
    (5, "action", "Move to Safe Area", 3),
    (6, "fallback", "PPA Object at Goal", 0),
    (7, "condition", "Object at Goal", 6),
    (8, "sequence", "Sequence", 6),
    (9, "fallback", "PPA Object in Gripper", 8),
    (10, "condition", "Object in Gripper", 9),
    (11, "sequence", "Sequence", 9),
    (12, "fallback", "PPA Near Object", 11),
    (13, "condition", "Near Object", 12),
    (14, "sequence", "Sequence", 12),
    (15, "condition", "Free path to Object exists", 14),
    (16, "action", "Move to Object", 14),
    (17, "action", "Grasp Object", 11),
    (18, "fallback", "PPA Near Goal", 8),
    (19, "condition", "Near Goal", 18),
    (20, "sequence", "Sequence", 18),
    (21, "condition", "Free path to Goal exists", 20),
    (22, "action", "Move to Goal", 20),
    (23, "action", "Place Object", 8),
    (24, "sequence", "Sequence", 6),
    (25, "condition", "Agent Nearby", 24),
    (26, "fallback", "PPA Robot has $", 24),
    (27, "condition", "Robot has $", 26),
    (28, "sequence", "Sequence", 26),
    (29, "condition", "Paid Task Available", 28),
    (30, "action", "Do Task and Earn $", 28),
    (31, "action", "Pay Agent to Place Object", 24),
]


def test_figure_5_node_by_node():
    tree = tree_of("mobile_manipulator")
    nodes = tree.to_json()["nodes"]
    assert len(nodes) == len(FIG5)
    for (i, kind, label, parent), n in zip(FIG5, nodes):
        assert (n["id"], n["kind"], n["label"]) == (i, kind, label)
        assert tree.parent[i] == parent
        if parent >= 0:
            assert i in nodes[parent]["children"]
    assert nodes[31]["action"] == "pay_agent"
    assert nodes[2]["literal"] == "in_safe_area"
    assert nodes[0]["children"] == [1, 6]
    assert nodes[6]["children"] == [7, 8, 24]
    assert tree.recursion == []


def test_achievers_in_file_order_and_only_post_makes_an_achiever():
    tree = tree_of("door_dashed")
    # Place Object before Pay Agent under PPA Object at Goal
    ppa = [n for n in tree.to_json()["nodes"] if n.get("achieves") == "object_at_goal"][0]
    options = ppa["children"][1:]
    last = [tree.action(tree.children(o)[-1]).id for o in options]
    assert last == ["place_object", "pay_agent"]
    # Drop Object has near_object in its effects, but it does not achieve near_object
    near = [n for n in tree.to_json()["nodes"] if n.get("achieves") == "near_object"]
    for n in near:
        assert [tree.action(tree.children(o)[-1]).id for o in n["children"][1:]] == ["move_to_object"]


def test_recursion_is_cut_and_reported(tmp_path):
    p = tmp_path / "loop.yaml"
    p.write_text("btmc: 1\nname: loop\nconditions: {a: A, b: B}\ngoals: [a]\n"
                 "actions:\n  get_a: {pre: [b], post: [a]}\n  get_b: {pre: [a], post: [b]}\n")
    from btmc.model import load
    tree = backchain.build(load(str(p)))
    assert [tree.label(i) for i in range(len(tree))] == [
        "Sequence", "PPA A", "A", "Sequence", "PPA B", "B", "Sequence", "A", "get_b", "get_a"]
    (stop,) = tree.recursion
    assert (stop.node, stop.literal, stop.ppa_path) == (7, Lit("a"), (1,))


def test_max_nodes_names_the_size_and_the_multiplying_literals(tmp_path):
    from btmc.model import load
    text = ["btmc: 1", "name: wide", "conditions:"] + ["  c%d: C%d" % (i, i) for i in range(12)]
    text += ["goals: [c0]", "actions:"]
    for i in range(11):
        text += ["  a%d:" % i, "    pre: [%s]" % ", ".join("c%d" % j for j in range(i + 1, 12)),
                 "    post: [c%d]" % i]
    p = tmp_path / "wide.yaml"
    p.write_text("\n".join(text) + "\n")
    model = load(str(p))
    total, counts = backchain.tree_size(model)
    try:
        backchain.build(model, max_nodes=1000)
        raise AssertionError("expected ResourceLimit")
    except ResourceLimit as exc:
        msg = str(exc)
    assert format(total, ",") in msg and "c11" in msg or "c10" in msg
    assert total == len(backchain.build(model, max_nodes=None))


def test_tick_table_1():
    tree = tree_of("mobile_manipulator")
    assert tick(tree, {"in_safe_area", "object_at_goal"}) == (SUCCESS, None)
    assert tick(tree, set()) == (FAILURE, None)
    assert tick(tree, {"free_path_to_safe_area"}) == (RUNNING, 5)
    assert tick(tree, {"in_safe_area", "free_path_to_object"}) == (RUNNING, 16)
    assert tick(tree, {"in_safe_area", "near_object", "free_path_to_object"}) == (RUNNING, 17)
    assert tick(tree, {"in_safe_area", "object_in_gripper", "free_path_to_goal"}) == (RUNNING, 22)
    assert tick(tree, {"in_safe_area", "object_in_gripper", "near_goal", "free_path_to_goal"}) == (RUNNING, 23)
    assert tick(tree, {"in_safe_area", "agent_nearby", "paid_task_available"}) == (RUNNING, 30)
    assert tick(tree, {"in_safe_area", "agent_nearby", "robot_has_money"}) == (RUNNING, 31)
    # the tick is memoryless and pure: the same state, the same answer
    assert tick(tree, {"free_path_to_safe_area"}) == (RUNNING, 5)


@settings(max_examples=150, deadline=None, suppress_health_check=list(HealthCheck))
@given(models(max_conditions=7, max_actions=5, disturbances=False))
def test_lemma_3_and_or_success_region_never_fails(model):
    """Lemma 3: S0^AO is inside S0 union R0."""
    try:
        tree = backchain.build(model, max_nodes=300)
    except ResourceLimit:
        return
    sem = Semantics(tree)
    ao = bit_predicate(model, analysis.ao_formula(tree))
    for s in range(1 << sem.n):
        if ao(s):
            assert sem.select(s)[0] in (SUCCESS, RUNNING)
