"""Table III, Table IV (ACC, Lemma 2) and Figure 7 (And-Or tree, Definition 9)."""

from __future__ import annotations

from btmc import analysis
from btmc.formula import evaluate
from btmc.formula_parse import parse

from helpers import run_json, tree_of, model_path

TABLE_III = {
    "Move to Safe Area": [],
    "Move to Object": ["In Safe Area"],
    "Grasp Object": ["In Safe Area"],
    "Move to Goal": ["In Safe Area", "Object in Gripper"],
    "Place Object": ["In Safe Area"],
    "Do Task and Earn $": ["In Safe Area", "Agent Nearby"],
    "Pay Agent to Place Object": ["In Safe Area"],
}


def test_table_iii_acc_of_all_seven_actions():
    rows = analysis.acc_table(tree_of("mobile_manipulator"))
    assert {r["label"]: r["acc_labels"] for r in rows} == TABLE_III
    assert [r["node"] for r in rows] == [5, 16, 17, 22, 23, 30, 31]
    assert {r["label"]: r["post_labels"] for r in rows}["Grasp Object"] == ["Object in Gripper"]


def test_table_iv_drop_object_dashed_and_dotted():
    dashed = [r for r in analysis.acc_table(tree_of("door_dashed")) if r["action"] == "drop_object"]
    assert [(r["node"], r["acc_labels"]) for r in dashed] == [(36, ["In Safe Area", "Object in Gripper"])]
    assert dashed[0]["post_labels"] == ["Empty Gripper"]
    tree = tree_of("door_dotted")
    dotted = {r["node"]: r["acc_labels"] for r in analysis.acc_table(tree) if r["action"] == "drop_object"}
    # node 24: Drop Object under Place Object's first precondition, Free path to Goal (dotted)
    assert dotted[24] == ["In Safe Area"]
    assert [tree.label(p) for p in tree.path(24)[:4]] == [
        "Sequence", "PPA Object at Goal", "Sequence", "PPA Free path to Goal exists"]


def test_acc_sources_name_the_sequence_and_the_left_sibling():
    tree = tree_of("mobile_manipulator")
    src = analysis.acc_sources(tree, 22)
    assert [(str(s.literal), s.sequence, s.sibling) for s in src] == [
        ("in_safe_area", 0, 1), ("object_in_gripper", 8, 9)]


# Figure 7, read off the figure: the And-Or tree of Figure 5
FIG7 = ("(in_safe_area | free_path_to_safe_area) & (object_at_goal | "
        "(object_in_gripper | near_object | free_path_to_object) & (near_goal | free_path_to_goal) | "
        "agent_nearby & (robot_has_money | paid_task_available))")


def test_figure_7_and_or_formula_equivalent_on_all_states():
    tree = tree_of("mobile_manipulator")
    ao = analysis.ao_formula(tree)
    fig7 = parse(FIG7)
    conds = list(tree.model.conditions)
    for s in range(1 << len(conds)):
        state = {c: bool(s >> i & 1) for i, c in enumerate(conds)}
        assert evaluate(ao, state) == evaluate(fig7, state)
    # the caption's example: all three free paths suffice
    assert evaluate(ao, {c: c.startswith("free_path") for c in conds})


def test_and_or_tree_structure(capsys):
    rc, data = run_json(capsys, "andor", model_path("mobile_manipulator"), "--json")
    assert rc == 0
    kinds = [n["kind"] for n in data["nodes"]]
    assert kinds.count("and") == 8 and kinds.count("or") == 6 and kinds.count("condition") == 11
    assert data["nodes"][0] == {"id": 0, "kind": "and", "label": "AND", "children": [1, 5], "bt_node": 0}
    assert all(n["kind"] != "action" for n in data["nodes"])
    assert parse(data["formula"]) is not None


def test_flattened_form_selects_like_the_tree_on_every_state():
    """Section IV-D: Fallback(Sequence(G), Sequence(C_i, A_i)...) with C_i the
    green literals and the negated red ones picks the tree's action."""
    from btmc.flatten import flatten
    from btmc.semantics import Semantics
    for name in ("mobile_manipulator", "door_dashed", "door_dotted", "fire_alarm"):
        tree = tree_of(name)
        sem = Semantics(tree)
        rows = flatten(tree)
        for s in sem.domain_states():
            status, k = sem.select(s)
            if all(sem.holds(g, s) for g in tree.model.goals):
                assert status == "success"
                continue
            first = next((r.node for r in rows if all(sem.holds(l, s) for l in r.condition)), None)
            assert first == k, (name, sem.true_conditions(s))


def test_teleo_reactive_report_mobile_manipulator():
    from btmc.flatten import teleo_reactive
    tree = tree_of("mobile_manipulator")
    rows = {r.node: r.status for r in teleo_reactive(tree)}
    assert rows[23] == "holds" and rows[31] == "holds"    # placing / paying reaches the goal row
    assert rows[5] == "fails" and rows[16] == "fails"     # progress runs left to right here
