"""PDDL import (docs/pddl.md): the mapping (naive grounding, where every atom is a
condition, and the planner-style default), ordering, tree sizes, YAML round trip, errors."""

from __future__ import annotations

import os
from collections import Counter

import pytest

pytest.importorskip("pddl")

from btmc import backchain                                    # noqa: E402
from btmc.cli import main                                    # noqa: E402
from btmc.errors import InputError                           # noqa: E402
from btmc.formula import Lit, to_text                        # noqa: E402
from btmc.model import load                                  # noqa: E402
from btmc.pddl import ground, load_pddl, sanitize, to_yaml   # noqa: E402
from btmc.pddl.measure import tree_counts                    # noqa: E402
from btmc.tree import ACTION, CONDITION, FALLBACK, SEQUENCE                                 # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
BW = os.path.join(HERE, "..", "models", "pddl", "blocksworld")
DOMAIN = os.path.join(BW, "domain.pddl")
TWO = os.path.join(BW, "problem-2blocks.pddl")
SUSSMAN = os.path.join(BW, "sussman.pddl")
MUTEX = os.path.join(BW, "mutex.yaml")


def L(text: str) -> Lit:
    return Lit(text.lstrip("!"), not text.startswith("!"))


def lits(*texts) -> tuple[Lit, ...]:
    return tuple(L(t) for t in texts)


# ---------------------------------------------------------------------------
# Grounding
# ---------------------------------------------------------------------------

def test_two_blocks_conditions_in_documented_order():
    m = load_pddl(DOMAIN, TWO, naive=True)
    assert list(m.conditions) == [
        "on_a_a", "on_a_b", "on_b_a", "on_b_b", "ontable_a", "ontable_b",
        "clear_a", "clear_b", "handempty", "holding_a", "holding_b"]
    assert m.conditions["on_a_b"] == "(on a b)"
    assert m.conditions["handempty"] == "(handempty)"
    # planner-style: (on a a) and (on b b) can never hold from (:init), the order stays
    assert list(load_pddl(DOMAIN, TWO).conditions) == [
        "on_a_b", "on_b_a", "ontable_a", "ontable_b",
        "clear_a", "clear_b", "handempty", "holding_a", "holding_b"]


def test_two_blocks_actions_in_priority_order():
    g = ground(DOMAIN, TWO, naive=True)
    ids = [a.id for a in g.model.actions]
    assert ids == ["pick_up_a", "pick_up_b", "put_down_a", "put_down_b",
                   "stack_a_a", "stack_a_b", "stack_b_a", "stack_b_b",
                   "unstack_a_a", "unstack_a_b", "unstack_b_a", "unstack_b_b"]
    assert g.info.ground_counts == {"pick-up": 2, "put-down": 2, "stack": 4, "unstack": 4}
    assert g.model.goals == lits("on_a_b")
    assert g.model.constraints == ()
    g = ground(DOMAIN, TWO)                        # (stack a a) needs (holding a) and (clear a): mutex
    assert [a.id for a in g.model.actions] == [
        "pick_up_a", "pick_up_b", "put_down_a", "put_down_b",
        "stack_a_b", "stack_b_a", "unstack_a_b", "unstack_b_a"]
    assert g.info.ground_counts == {"pick-up": 2, "put-down": 2, "stack": 2, "unstack": 2}


def test_action_mapping_pre_post_effects():
    m = load_pddl(DOMAIN, TWO)
    stack = m.action("stack_a_b")
    assert stack.label == "(stack a b)"
    assert stack.pre == lits("holding_a", "clear_b")
    assert stack.post == lits("clear_a", "handempty", "on_a_b")          # add effects, PDDL order
    assert stack.effects == lits("!holding_a", "!clear_b")               # deletes, PDDL order
    assert stack.changes == () and stack.duration == 1
    pick = m.action("pick_up_a")
    assert pick.pre == lits("clear_a", "ontable_a", "handempty")
    assert pick.post == lits("holding_a")
    assert pick.effects == lits("!ontable_a", "!clear_a", "!handempty")


def test_delete_that_is_also_an_add_is_dropped():
    """(stack a a) adds and deletes (clear a): PDDL applies deletes first, the add wins."""
    m = load_pddl(DOMAIN, TWO, naive=True)
    self_stack = m.action("stack_a_a")
    assert self_stack.post == lits("clear_a", "handempty", "on_a_a")
    assert self_stack.effects == lits("!holding_a")
    self_unstack = m.action("unstack_a_a")
    assert self_unstack.post == lits("holding_a", "clear_a")
    assert self_unstack.effects == lits("!handempty", "!on_a_a")


def test_sussman_grounding_counts_and_init():
    g = ground(DOMAIN, SUSSMAN, naive=True)
    assert len(g.model.conditions) == 9 + 3 + 3 + 1 + 3
    assert g.info.ground_counts == {"pick-up": 3, "put-down": 3, "stack": 9, "unstack": 9}
    p = ground(DOMAIN, SUSSMAN)
    assert len(p.model.conditions) == 6 + 3 + 3 + 1 + 3
    assert p.info.ground_counts == {"pick-up": 3, "put-down": 3, "stack": 6, "unstack": 6}
    assert p.info.init == g.info.init
    assert g.model.goals == lits("on_a_b", "on_b_c")
    assert g.info.init == ("on_c_a", "ontable_a", "ontable_b", "clear_b", "clear_c", "handempty")
    assert g.model.description.endswith(
        "init: on_c_a ontable_a ontable_b clear_b clear_c handempty")
    assert g.model.pddl is g.info
    assert g.info.objects == ("a", "b", "c")


def test_distinct_drops_repeated_objects():
    g = ground(DOMAIN, SUSSMAN, distinct=True, naive=True)
    assert g.info.ground_counts == {"pick-up": 3, "put-down": 3, "stack": 6, "unstack": 6}
    assert "stack_a_a" not in g.model.action_index
    assert [a.id for a in g.model.actions][6:9] == ["stack_a_b", "stack_a_c", "stack_b_a"]


def test_action_lines_point_into_the_domain():
    m = load_pddl(DOMAIN, TWO)
    with open(DOMAIN) as fh:
        lines = fh.read().splitlines()
    for a in m.actions:
        op = a.label.strip("()").split()[0]
        assert lines[a.line - 1].strip() == "(:action %s" % op


def test_sanitize():
    assert sanitize("on", "a", "b") == "on_a_b"
    assert sanitize("pick-up", "Block-1") == "pick_up_block_1"
    assert sanitize("9lives") == "_9lives"


# ---------------------------------------------------------------------------
# Tree sizes (Algorithm 1): naive grounding vs distinct objects
# ---------------------------------------------------------------------------

def test_two_blocks_tree_size_naive_and_distinct():
    assert tree_counts(load_pddl(DOMAIN, TWO, naive=True)) == (40_854, 8_905, 3_878)
    assert tree_counts(load_pddl(DOMAIN, TWO, distinct=True, naive=True)) == (4_873, 1_080, 545)
    assert tree_counts(load_pddl(DOMAIN, TWO)) == (4_873, 1_080, 545)


def test_two_blocks_built_tree_matches_the_count():
    m = load_pddl(DOMAIN, TWO)
    tree = backchain.build(m, max_nodes=None)
    assert len(tree) == 4_873
    assert Counter(tree.kind) == Counter({CONDITION: 2_167, SEQUENCE: 1_081, ACTION: 1_080,
                                          FALLBACK: 545})


def test_prune_with_mutexes_gives_the_distinct_grounding_for_blocksworld():
    pruned = ground(DOMAIN, TWO, MUTEX, prune=True, naive=True)
    distinct = load_pddl(DOMAIN, TWO, distinct=True, naive=True)
    assert [a.id for a in pruned.model.actions] == [a.id for a in distinct.actions]
    assert pruned.info.impossible == ("stack_a_a", "stack_b_b", "unstack_a_a", "unstack_b_b")


def test_sussman_tree_size_without_building():
    """About 2.5 million nodes, 536,000 action nodes (issue 6), for distinct objects."""
    assert tree_counts(load_pddl(DOMAIN, SUSSMAN, distinct=True, naive=True)) == (
        2_507_479, 536_468, 256_664)
    assert tree_counts(load_pddl(DOMAIN, SUSSMAN, MUTEX, prune=True, naive=True))[:2] == (
        2_507_479, 536_468)
    assert tree_counts(load_pddl(DOMAIN, SUSSMAN, naive=True))[:2] == (15_981_241, 3_391_266)
    assert tree_counts(load_pddl(DOMAIN, SUSSMAN))[:2] == (2_507_479, 536_468)


# ---------------------------------------------------------------------------
# YAML
# ---------------------------------------------------------------------------

def _same(a, b) -> None:
    assert a.name == b.name
    assert a.description == b.description
    assert a.conditions == b.conditions and list(a.conditions) == list(b.conditions)
    assert a.goals == b.goals
    strip = lambda m: [(x.id, x.label, x.pre, x.post, x.effects, x.changes, x.duration)  # noqa
                       for x in m.actions]
    assert strip(a) == strip(b)
    assert [c.text for c in a.constraints] == [c.text for c in b.constraints]
    assert [to_text(c.formula) for c in a.constraints] == [to_text(c.formula) for c in b.constraints]
    assert a.disturbances == b.disturbances == ()
    assert a.initial_text == b.initial_text and to_text(a.initial) == to_text(b.initial)


@pytest.mark.parametrize("problem", [TWO, SUSSMAN])
@pytest.mark.parametrize("options", [{}, {"mutex": MUTEX}, {"mutex": MUTEX, "prune": True,
                                                             "duration": 3}, {"naive": True},
                                     {"invariants": False}])
def test_yaml_round_trip(tmp_path, problem, options):
    m = load_pddl(DOMAIN, problem, **options)
    path = tmp_path / "model.yaml"
    path.write_text(to_yaml(m))
    back = load(str(path))
    _same(m, back)
    assert back.sha256 == m.sha256                 # the same bytes whichever way it is read
    assert _content(to_yaml(back)) == _content(to_yaml(m))     # the comments need model.pddl


def _content(text: str) -> list[str]:
    return [line for line in text.splitlines() if not line.lstrip().startswith("#")]


def test_yaml_quotes_ids_yaml_would_misread(tmp_path):
    dom = tmp_path / "d.pddl"
    dom.write_text("(define (domain yn) (:requirements :strips)"
                   " (:predicates (on) (no) (null))"
                   " (:action yes :parameters () :precondition (and (not (on)) (null))"
                   " :effect (and (on) (no) (not (null)))))")
    prob = tmp_path / "p.pddl"
    prob.write_text("(define (problem p) (:domain yn) (:init (null)) (:goal (and (on) (no))))")
    m = load_pddl(str(dom), str(prob))
    text = to_yaml(m)
    assert "  'on': (on)" in text and "pre: ['!on', 'null']" in text
    out = tmp_path / "m.yaml"
    out.write_text(text)
    _same(m, load(str(out)))


def test_duration_option():
    m = load_pddl(DOMAIN, TWO, duration=5)
    assert {a.duration for a in m.actions} == {5}
    assert "duration: 5" in to_yaml(m)


# ---------------------------------------------------------------------------
# The command line
# ---------------------------------------------------------------------------

def test_cli_stdout(capsys):
    assert main(["import", "pddl", DOMAIN, TWO]) == 0
    out = capsys.readouterr().out
    assert out == to_yaml(load_pddl(DOMAIN, TWO))
    assert main(["import", "pddl", DOMAIN, TWO, "--naive-grounding", "--no-invariants"]) == 0
    assert capsys.readouterr().out == to_yaml(load_pddl(DOMAIN, TWO, naive=True, invariants=False))


def test_cli_output_file(tmp_path, capsys):
    target = tmp_path / "bw.yaml"
    assert main(["import", "pddl", DOMAIN, SUSSMAN, "--mutex", MUTEX, "--distinct",
                 "-o", str(target)]) == 0
    captured = capsys.readouterr()
    assert captured.out == ""
    m = load(str(target))
    # the mutex file grounds to 48 constraints; the 3 of "!(on ?x ?x)" are about atoms
    # compiled away as false and say nothing; 52 are inferred from (:init)
    assert len(load_pddl(DOMAIN, SUSSMAN, MUTEX, naive=True).constraints) == 48
    assert len(load_pddl(DOMAIN, SUSSMAN).constraints) == 52
    assert len(m.constraints) == 45 + 52
    assert not {"!on_a_a", "!on_b_b", "!on_c_c"} & {c.text for c in m.constraints}
    assert ("16 conditions, 18 actions (pick-up 3, put-down 3, stack 6, unstack 6), 97 "
            "constraints; naive grounding 19 atoms, 24 actions") in captured.err
    assert len(m.actions) == 18


def test_cli_usage_errors(capsys):
    assert main(["import"]) == 2
    assert main(["import", "pddl", DOMAIN]) == 2
    assert main(["import", "pddl", DOMAIN, TWO, "--duration", "0"]) == 2
    err = capsys.readouterr().err
    assert "--duration" in err


# ---------------------------------------------------------------------------
# Errors: one line, exit 2, the file and the line
# ---------------------------------------------------------------------------

GOOD_DOMAIN = """(define (domain d)
  (:requirements :strips :typing)
  (:types block)
  (:predicates (p ?x - block) (q))
  (:action a
    :parameters (?x - block)
    :precondition (p ?x)
    :effect (and (q) (not (p ?x)))))
"""
GOOD_PROBLEM = """(define (problem pr)
  (:domain d)
  (:objects k - block)
  (:init (p k))
  (:goal (and (q))))
"""


def _replace(text: str, old: str, new: str) -> str:
    assert old in text
    return text.replace(old, new)


DOMAIN_ERRORS = [
    ("unbalanced", GOOD_DOMAIN[:-2], 8, "unexpected end of file"),
    ("bad keyword", _replace(GOOD_DOMAIN, ":effect", ":effekt"), 8, "unexpected"),
    ("or", _replace(GOOD_DOMAIN, ":precondition (p ?x)", ":precondition\n (or (p ?x) (q))"), 8,
     "(or ...) needs the requirement :disjunctive-preconditions"),
    ("when", _replace(_replace(GOOD_DOMAIN, ":typing", ":typing :conditional-effects"),
                      "(and (q) (not (p ?x)))", "(when (p ?x) (q))"), 5,
     "effect (when"),
    ("unknown type", _replace(GOOD_DOMAIN, "(?x - block)", "(?x - blok)"), 6, "blok"),
    ("id collision", _replace(GOOD_DOMAIN, "(q))", "(q) (p-k))"), 4,
     "both map to the condition id 'p_k'"),
    ("reserved id", _replace(GOOD_DOMAIN, "(q))", "(q) (true))"), 4, "not a valid condition id"),
    ("id collision, fluent", _replace(_replace(GOOD_DOMAIN, "(q))", "(q) (p-k))"),
                                      "(and (q) (not", "(and (q) (p-k) (not"), 4,
     "both map to the condition id 'p_k'"),
    ("reserved id, fluent", _replace(_replace(GOOD_DOMAIN, "(q))", "(q) (true))"),
                                     "(and (q) (not", "(and (q) (true) (not"), 4,
     "not a valid condition id"),
]


def test_an_operator_that_only_deletes_is_left_out(tmp_path):
    """It achieves nothing, so no tree holds it (IPC termes' destroy-block has
    no add effect of a fluent): its ground actions are listed, not an error."""
    from btmc.pddl import load_pddl
    dom, prob = tmp_path / "domain.pddl", tmp_path / "problem.pddl"
    dom.write_text(_replace(GOOD_DOMAIN, "(:action a", "(:action b :parameters (?x - block) :precondition (q)\n"
                            "    :effect (not (q)))\n  (:action a"))
    prob.write_text(GOOD_PROBLEM)
    model = load_pddl(str(dom), str(prob))
    assert [a.id for a in model.actions] == ["a_k"]
    assert model.pddl.no_objective == ("(b k)",)


@pytest.mark.parametrize("name,text,line,message", DOMAIN_ERRORS, ids=[e[0] for e in DOMAIN_ERRORS])
def test_domain_errors(tmp_path, capsys, name, text, line, message):
    """Planner-style grounding never makes a static atom a condition, so the
    id errors of static atoms show with --naive-grounding (and of fluent ones always)."""
    dom, prob = tmp_path / "domain.pddl", tmp_path / "problem.pddl"
    dom.write_text(text)
    prob.write_text(GOOD_PROBLEM)
    naive = ["--naive-grounding"] if name in ("id collision", "reserved id") else []
    assert main(["import", "pddl", str(dom), str(prob)] + naive) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    err = captured.err
    assert err.count("\n") == 1, err
    assert err.startswith("%s:%d: key '" % (dom, line)), err
    assert message in err, err


PROBLEM_ERRORS = [
    ("other domain", _replace(GOOD_PROBLEM, "(:domain d)", "(:domain e)"), 2, "for domain 'e'"),
    ("unknown object", _replace(GOOD_PROBLEM, "(:goal (and (q)))", "(:goal (and (p z)))"), 5,
     "(p z) is not a ground atom"),
    ("unknown predicate", _replace(GOOD_PROBLEM, "(:goal (and (q)))", "(:goal (and (r k)))"), 5,
     "predicate 'r' is not declared"),
    ("or goal", _replace(GOOD_PROBLEM, "(:goal (and (q)))", "(:goal (or (q) (p k)))"), 5,
     "(or ...) needs the requirement"),
    ("empty goal", _replace(GOOD_PROBLEM, "(:goal (and (q)))", "(:goal (and))"), 5,
     "the goal is empty"),
    ("bad character", _replace(GOOD_PROBLEM, "(:init (p k))", "(:init (p k) %)"), 4,
     "unexpected character '%'"),
]


@pytest.mark.parametrize("name,text,line,message", PROBLEM_ERRORS,
                         ids=[e[0] for e in PROBLEM_ERRORS])
def test_problem_errors(tmp_path, capsys, name, text, line, message):
    dom, prob = tmp_path / "domain.pddl", tmp_path / "problem.pddl"
    dom.write_text(GOOD_DOMAIN)
    prob.write_text(text)
    assert main(["import", "pddl", str(dom), str(prob)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1, err
    assert err.startswith("%s:%d: key '" % (prob, line)), err
    assert message in err, err


def test_unreadable_and_binary_files(tmp_path):
    with pytest.raises(InputError, match="cannot read the file"):
        load_pddl(str(tmp_path / "missing.pddl"), TWO)
    binary = tmp_path / "bin.pddl"
    binary.write_bytes(b"\xff\xfe(")
    with pytest.raises(InputError, match="not UTF-8"):
        load_pddl(DOMAIN, str(binary))


def test_parse_error_leaves_tracebacklimit_alone(tmp_path):
    """pddl 0.5 sets sys.tracebacklimit = 0 and leaves it after a failed parse."""
    import sys
    before = getattr(sys, "tracebacklimit", "unset")
    bad = tmp_path / "bad.pddl"
    bad.write_text("(define (domain")
    with pytest.raises(InputError):
        load_pddl(str(bad), TWO)
    assert getattr(sys, "tracebacklimit", "unset") == before


# ---------------------------------------------------------------------------
# Beyond blocksworld: typing hierarchy, constants, equality, costs, negative goals
# ---------------------------------------------------------------------------

def test_types_constants_equality_costs(tmp_path):
    dom = tmp_path / "d.pddl"
    dom.write_text("""(define (domain t)
  (:requirements :strips :negative-preconditions :equality :typing :action-costs)
  (:types thing - object block - thing)
  (:constants table - thing)
  (:predicates (p ?x - thing) (q))
  (:functions (total-cost) - number)
  (:action a :parameters (?x - thing ?y - block)
    :precondition (and (not (p ?x)) (not (= ?x ?y)))
    :effect (and (p ?x) (increase (total-cost) 1)))
  (:action b :parameters () :precondition (and) :effect (q)))""")
    prob = tmp_path / "p.pddl"
    prob.write_text("""(define (problem x) (:domain t) (:objects b1 b2 - block)
  (:init (p table) (= (total-cost) 0)) (:goal (and (p b1) (not (q))))
  (:metric minimize (total-cost)))""")
    g = ground(str(dom), str(prob), naive=True)
    m = g.model
    assert list(m.conditions) == ["p_table", "p_b1", "p_b2", "q"]
    assert [a.id for a in m.actions] == ["a_table_b1", "a_table_b2", "a_b1_b2", "a_b2_b1", "b"]
    assert g.info.dropped_by_equality == 2                 # (a b1 b1), (a b2 b2)
    assert m.action("a_b1_b2").pre == lits("!p_b1")        # the true equality leaves pre
    assert m.action("b").pre == ()
    assert m.goals == lits("p_b1", "!q")
    assert g.info.init == ("p_table",)
    # planner-style: (p table) holds initially and nothing deletes it, so it is
    # compiled away as true, and (a table ?y), which needs (not (p table)), can never run
    p = ground(str(dom), str(prob))
    assert list(p.model.conditions) == ["p_b1", "p_b2", "q"]
    assert [a.id for a in p.model.actions] == ["a_b1_b2", "a_b2_b1", "b"]
    assert p.info.always_true == ("(p table)",)
    assert p.model.initial_text == "!p_b1 & !p_b2 & !q"


def test_either_types(tmp_path):
    dom = tmp_path / "d.pddl"
    dom.write_text("""(define (domain e) (:requirements :strips :typing) (:types cup plate - object)
  (:predicates (clean ?x - (either cup plate)) (dry ?x - cup))
  (:action wash :parameters (?x - (either cup plate)) :precondition (not (clean ?x))
    :effect (clean ?x)))""")
    prob = tmp_path / "p.pddl"
    prob.write_text("(define (problem p) (:domain e) (:objects c1 - cup p1 - plate) (:init)"
                    " (:goal (and (clean c1) (clean p1))))")
    m = load_pddl(str(dom), str(prob), naive=True)
    assert list(m.conditions) == ["clean_c1", "clean_p1", "dry_c1"]
    assert [a.id for a in m.actions] == ["wash_c1", "wash_p1"]
    assert m.pddl.init == ()
    p = load_pddl(str(dom), str(prob))                     # dry is static: compiled away
    assert list(p.conditions) == ["clean_c1", "clean_p1"] and p.pddl.static_predicates == ("dry",)
    assert [a.id for a in p.actions] == ["wash_c1", "wash_p1"]


def test_grounding_limits(tmp_path, monkeypatch):
    import btmc.pddl.task as gr
    monkeypatch.setattr(gr, "MAX_CONDITIONS", 10)
    with pytest.raises(InputError, match="more than 10 conditions"):
        load_pddl(DOMAIN, TWO, naive=True)
    monkeypatch.setattr(gr, "MAX_CONDITIONS", 1000)
    monkeypatch.setattr(gr, "MAX_GROUND_ACTIONS", 10)
    with pytest.raises(InputError, match="more than 10 actions"):
        load_pddl(DOMAIN, TWO, naive=True)
    with pytest.raises(InputError, match="more than 10 actions"):
        load_pddl(DOMAIN, TWO)
