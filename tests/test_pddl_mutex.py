"""Mutex side files (docs/pddl.md, "Mutex files") and the soundness of the
blocksworld mutexes shipped in models/pddl/blocksworld/mutex.yaml."""

from __future__ import annotations

import itertools
import os

import pytest

pytest.importorskip("pddl")

from btmc.errors import InputError                          # noqa: E402
from btmc.formula import evaluate, to_text                  # noqa: E402
from btmc.pddl import contradicts, ground, load_pddl        # noqa: E402
from btmc.pddl.mutex import canonical                       # noqa: E402
from btmc.formula_parse import parse                        # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
BW = os.path.join(HERE, "..", "models", "pddl", "blocksworld")
DOMAIN = os.path.join(BW, "domain.pddl")
TWO = os.path.join(BW, "problem-2blocks.pddl")
SUSSMAN = os.path.join(BW, "sussman.pddl")
MUTEX = os.path.join(BW, "mutex.yaml")


def _write(tmp_path, text: str) -> str:
    path = tmp_path / "mutex.yaml"
    path.write_text(text)
    return str(path)


def _texts(model) -> list[str]:
    return [c.text for c in model.constraints]


def test_lifted_patterns_ground_with_distinct_variables(tmp_path):
    mutex = _write(tmp_path, 'constraints:\n'
                             '  - "(holding ?x) -> !(handempty)"\n'
                             '  - "!((holding ?x) & (holding ?y))"\n'
                             '  - "!(on ?x ?x)"\n'
                             '  - "(on ?x ?y) -> !(on ?y ?x)"\n')
    m = load_pddl(DOMAIN, SUSSMAN, mutex, naive=True)
    assert _texts(m) == [
        "holding_a -> !handempty", "holding_b -> !handempty", "holding_c -> !handempty",
        "!(holding_a & holding_b)", "!(holding_a & holding_c)", "!(holding_b & holding_c)",
        "!on_a_a", "!on_b_b", "!on_c_c",
        "on_a_b -> !on_b_a", "on_a_c -> !on_c_a", "on_b_c -> !on_c_b"]
    assert [c.line for c in m.constraints][:4] == [2, 2, 2, 3]
    assert m.pddl.mutex_patterns == 4
    # planner-style, (on a a) is compiled away as false: "!(on ?x ?x)" grounds to nothing
    p = load_pddl(DOMAIN, SUSSMAN, mutex)
    src = p.pddl.constraint_sources
    hand = [c.text for i, c in enumerate(p.constraints) if not src[i].startswith("inferred")]
    assert hand == [t for t in _texts(m) if t not in ("!on_a_a", "!on_b_b", "!on_c_c")]


def test_ground_ids_and_ground_atoms_mix(tmp_path):
    mutex = _write(tmp_path, "constraints:\n  - handempty | holding_a | (holding b)\n"
                             "  - (on a b) -> !(clear_b)\n")
    m = load_pddl(DOMAIN, TWO, mutex, naive=True)
    assert _texts(m) == ["handempty | holding_a | holding_b", "on_a_b -> !clear_b"]


def test_shipped_mutex_counts():
    assert len(load_pddl(DOMAIN, TWO, MUTEX, naive=True).constraints) == 18
    assert len(load_pddl(DOMAIN, SUSSMAN, MUTEX, naive=True).constraints) == 48


def test_canonical_identifies_reordered_and_contrapositive_groundings():
    assert canonical(parse("a & b")) == canonical(parse("b & a"))
    assert canonical(parse("a -> !b")) == canonical(parse("b -> !a"))
    assert canonical(parse("!!a")) == canonical(parse("a"))
    assert canonical(parse("a -> b")) != canonical(parse("b -> a"))


def test_init_must_satisfy_the_mutexes(tmp_path):
    mutex = _write(tmp_path, "constraints:\n  - \"!(handempty)\"\n")
    with pytest.raises(InputError) as err:
        load_pddl(DOMAIN, TWO, mutex)
    assert str(err.value).startswith(mutex + ":2: key 'constraints': the initial state")


@pytest.mark.parametrize("text,line,message", [
    ("constraints:\n  - \"(onn ?x ?y)\"\n", 2, "unknown predicate 'onn'"),
    ("constraints:\n  - \"(on ?x)\"\n", 2, "on takes 2 arguments, got 1"),
    ("constraints:\n  - \"(on ?x ?y) ->\"\n", 2, "malformed formula"),
    ("constraints:\n  - \"(on a z)\"\n", 2, "(on a z) is not a ground atom"),
    ("constraints:\n  - 3\n", 2, "must be a formula"),
    ("mutexes: []\n", 1, "unknown key"),
    ("- a\n", 1, "a mapping with the key constraints"),
    ("constraints: [\n", 2, "not valid YAML"),
])
def test_mutex_file_errors(tmp_path, text, line, message):
    mutex = _write(tmp_path, text)
    with pytest.raises(InputError) as err:
        load_pddl(DOMAIN, TWO, mutex)
    assert str(err.value).startswith("%s:%d: key '" % (mutex, line)), str(err.value)
    assert message in str(err.value)
    assert "\n" not in str(err.value)


# ---------------------------------------------------------------------------
# Soundness of models/pddl/blocksworld/mutex.yaml: an inductive invariant
# ---------------------------------------------------------------------------

def _successor(action, state: dict) -> dict:
    """PDDL semantics: deletes, then adds (the model's post/effects encode exactly that)."""
    nxt = dict(state)
    for lit in action.forced:
        nxt[lit.cond] = lit.positive
    return nxt


def _holds(lits, state) -> bool:
    return all(state[lit.cond] == lit.positive for lit in lits)


def test_blocksworld_mutexes_inductive_two_blocks_exhaustive():
    """Every state of D (all 2^11 assignments filtered), every applicable ground
    action (naive grounding, so also (stack a a)): the successor is in D."""
    m = load_pddl(DOMAIN, TWO, MUTEX, naive=True)
    conds = list(m.conditions)
    in_d = 0
    for bits in itertools.product((False, True), repeat=len(conds)):
        state = dict(zip(conds, bits))
        if not all(evaluate(c.formula, state) for c in m.constraints):
            continue
        in_d += 1
        for a in m.actions:
            if _holds(a.pre, state):
                nxt = _successor(a, state)
                bad = [c.text for c in m.constraints if not evaluate(c.formula, nxt)]
                assert not bad, (a.id, state, bad)
    assert in_d == 56                   # of 2,048 assignments; 5 are reachable from (:init)


def _z3_formula(z3, f, var):
    from btmc.formula import And, Const, Iff, Implies, Not, Or, Var, fold

    def combine(node, kids):
        if isinstance(node, Const):
            return z3.BoolVal(node.value)
        if isinstance(node, Var):
            return var(node.name)
        if isinstance(node, Not):
            return z3.Not(kids[0])
        if isinstance(node, And):
            return z3.And(*kids)
        if isinstance(node, Or):
            return z3.Or(*kids)
        if isinstance(node, Implies):
            return z3.Implies(*kids)
        if isinstance(node, Iff):
            return kids[0] == kids[1]
        raise AssertionError(node)
    return fold(f, combine)


def _problem(tmp_path, n: int) -> str:
    blocks = ["b%d" % i for i in range(n)]
    path = tmp_path / ("tower%d.pddl" % n)
    init = " ".join("(on %s %s)" % (x, y) for x, y in zip(blocks, blocks[1:]))
    path.write_text("(define (problem tower%d) (:domain blocksworld) (:objects %s - block)"
                    " (:init (handempty) (clear b0) (ontable %s) %s)"
                    " (:goal (and (on %s %s))))" % (n, " ".join(blocks), blocks[-1], init,
                                                    blocks[-1], blocks[0]))
    return str(path)


@pytest.mark.parametrize("n", [3, 4])
def test_blocksworld_mutexes_inductive_z3(tmp_path, n):
    z3 = pytest.importorskip("z3")
    problem = SUSSMAN if n == 3 else _problem(tmp_path, n)
    m = load_pddl(DOMAIN, problem, MUTEX)
    now = {c: z3.Bool(c) for c in m.conditions}
    d_now = z3.And(*[_z3_formula(z3, c.formula, now.__getitem__) for c in m.constraints])
    for a in m.actions:
        forced = {lit.cond: lit.positive for lit in a.forced}
        nxt = {c: z3.BoolVal(forced[c]) if c in forced else now[c] for c in m.conditions}
        d_next = z3.And(*[_z3_formula(z3, c.formula, nxt.__getitem__) for c in m.constraints])
        pre = [now[lit.cond] if lit.positive else z3.Not(now[lit.cond]) for lit in a.pre]
        s = z3.Solver()
        s.add(d_now, *pre, z3.Not(d_next))
        assert s.check() == z3.unsat, (a.id, s.model())


def test_pruned_actions_are_really_impossible():
    """Every action --prune drops has a precondition inconsistent with D (Z3)."""
    z3 = pytest.importorskip("z3")
    g = ground(DOMAIN, SUSSMAN, MUTEX, prune=True)
    full = load_pddl(DOMAIN, SUSSMAN, MUTEX)
    now = {c: z3.Bool(c) for c in full.conditions}
    d = z3.And(*[_z3_formula(z3, c.formula, now.__getitem__) for c in full.constraints])
    for a in full.actions:
        s = z3.Solver()
        s.add(d, *[now[l.cond] if l.positive else z3.Not(now[l.cond]) for l in a.pre])
        dead = s.check() == z3.unsat
        assert (a.id in g.info.impossible) == dead, a.id     # complete here, sound always


def test_contradicts_three_valued():
    from btmc.formula import Lit
    from btmc.model import Constraint
    cons = [Constraint(t, parse(t), 1) for t in ("a -> !b", "c | d", "e <-> f")]
    assert contradicts([Lit("a"), Lit("b")], cons)
    assert contradicts([Lit("c", False), Lit("d", False)], cons)
    assert contradicts([Lit("a"), Lit("a", False)], [])
    assert not contradicts([Lit("a"), Lit("c", False)], cons)
    assert not contradicts([Lit("e")], cons)
    assert contradicts([Lit("e"), Lit("f", False)], cons)


def test_reachable_states_of_sussman_satisfy_the_mutexes():
    m = load_pddl(DOMAIN, SUSSMAN, MUTEX)
    start = {c: c in set(m.pddl.init) for c in m.conditions}
    seen, todo = {tuple(start.values())}, [start]
    while todo:
        state = todo.pop()
        assert all(evaluate(c.formula, state) for c in m.constraints)
        for a in m.actions:
            if _holds(a.pre, state):
                nxt = _successor(a, state)
                key = tuple(nxt.values())
                if key not in seen:
                    seen.add(key)
                    todo.append(nxt)
    assert len(seen) == 22              # 13 arrangements of 3 blocks + 9 with a block held
    assert to_text(m.constraints[0].formula) == "holding_a -> !handempty"
