"""The plan validator and the pyperplan wrapper (docs/pddl.md, "Plans")."""

from __future__ import annotations

import os
import sys
from collections import deque

import pytest

pytest.importorskip("pddl")

from btmc.pddl import ground                                     # noqa: E402
from btmc.pddl.parse import load                                 # noqa: E402
from btmc.pddl.plan import validate, validate_files, validate_model   # noqa: E402
from btmc.pddl.task import ground_planner                        # noqa: E402

FIX = os.path.join(os.path.dirname(os.path.abspath(__file__)), "fixtures", "pddl")
SMALL = [("blocksworld", "probBLOCKS-3-0"), ("blocksworld", "probBLOCKS-4-1"), ("hanoi", "pfile2"),
         ("miconic", "s2-0"), ("gripper", "prob-2balls"), ("logistics", "probLOGISTICS-2city-1pkg"),
         ("ferry", "p-3locs-2cars"), ("visitall", "problem02-half")]


def files(domain: str, problem: str) -> tuple[str, str]:
    return os.path.join(FIX, domain, "domain.pddl"), os.path.join(FIX, domain, problem + ".pddl")


def shortest(domain: str, problem: str) -> int:
    """Breadth-first search of the ground task: the length of a shortest plan."""
    task = ground_planner(load(domain, problem))
    goal = task.goal
    start = frozenset(task.init)
    dist, todo = {start: 0}, deque([start])
    while todo:
        s = todo.popleft()
        if all((atom in s) == positive for atom, positive in goal):
            return dist[s]
        for act in task.actions:
            if act.applicable(s):
                t = act.apply(s)
                if t not in dist:
                    dist[t] = dist[s] + 1
                    todo.append(t)
    raise AssertionError("unsolvable")


@pytest.mark.parametrize("domain,problem", SMALL, ids=["%s/%s" % c for c in SMALL])
def test_pyperplan_plans_validate_and_are_shortest(domain, problem):
    pytest.importorskip("pyperplan")
    from btmc.pddl.planner import solve
    d, p = files(domain, problem)
    r = solve(d, p, time_limit=120, search="astar")
    assert r.status == "solved" and r.optimal
    assert r.length == shortest(d, p)
    check = validate_files(d, p, r.plan)
    assert check.valid and check.applied == r.length and check.failed is None
    assert check.message == "the goal holds after step %d" % r.length
    # the same plan through the model's action ids
    g = ground(d, p)
    ids = [g.info.action_id(step) for step in r.plan]
    assert None not in ids
    assert [g.info.pddl_name(i).lower() for i in ids] == [s.lower() for s in r.plan]
    assert validate_model(g.model, ids).valid


def test_the_first_failing_step_is_named():
    d, p = files("blocksworld", "probBLOCKS-3-1")          # B on C on A, A on the table
    good = ["(UNSTACK B C)", "(PUT-DOWN B)", "(UNSTACK C A)", "(STACK C A)", "(PICK-UP A)",
            "(STACK A B)"]
    assert not validate_files(d, p, good).valid             # (STACK C A) puts C back: A is covered
    r = validate_files(d, p, good)
    assert r.failed == 4 and r.applied == 4
    assert r.message == "step 5 (PICK-UP A): precondition (clear A) is false"
    plan = ["(unstack b c)", "(put-down b)", "(unstack c a)", "(put-down c)", "(pick-up a)",
            "(stack a b)", "(pick-up c)", "(stack c a)"]
    assert validate_files(d, p, plan).valid
    r = validate_files(d, p, plan[:6])
    assert not r.valid and r.failed is None and r.applied == 6
    assert r.message == "the goal (on C A) is false after step 6"


@pytest.mark.parametrize("step,message", [
    ("(fly a b)", "no operator 'fly'"),
    ("(stack a)", "stack takes 2 arguments, got 1"),
    ("(pick-up z)", "'z' is not an object that fits pick-up"),
    ("()", "no operator ''"),
])
def test_malformed_steps(step, message):
    d, p = files("blocksworld", "probBLOCKS-3-1")
    r = validate_files(d, p, ["(unstack b c)", step])
    assert not r.valid and r.failed == 1
    assert r.message == "step 2 %s: %s" % (step, message)


def test_types_and_delete_then_add(tmp_path):
    """A typed domain: an object of the wrong type is refused; an atom deleted
    and added by the same step is true afterwards (PDDL: deletes first)."""
    dom = tmp_path / "d.pddl"
    dom.write_text("(define (domain t) (:requirements :strips :typing)\n"
                   " (:types room ball) (:predicates (at ?b - ball ?r - room) (lit ?r - room))\n"
                   " (:action kick :parameters (?b - ball ?r - room)\n"
                   "  :precondition (at ?b ?r) :effect (and (not (at ?b ?r)) (at ?b ?r) (lit ?r))))\n")
    prob = tmp_path / "p.pddl"
    prob.write_text("(define (problem p) (:domain t) (:objects r - room b - ball)\n"
                    " (:init (at b r)) (:goal (and (lit r) (at b r))))\n")
    lifted = load(str(dom), str(prob))
    assert validate(lifted, ["(kick b r)"]).valid
    r = validate(lifted, ["(kick r b)"])
    assert r.message == "step 1 (kick r b): 'r' is not an object that fits kick"


def test_unsolvable_is_proved(tmp_path):
    pytest.importorskip("pyperplan")
    from btmc.pddl.planner import solve
    d, _ = files("blocksworld", "probBLOCKS-2-0")
    prob = tmp_path / "p.pddl"
    prob.write_text("(define (problem cycle) (:domain BLOCKS) (:objects A B)\n"
                    "(:INIT (CLEAR A) (CLEAR B) (ONTABLE A) (ONTABLE B) (HANDEMPTY))\n"
                    "(:goal (AND (ON A B) (ON B A))))\n")
    for search in ("astar", "bfs", "gbfs"):
        r = solve(d, str(prob), time_limit=60, search=search)
        assert r.status == "unsolvable" and r.plan is None, (search, r)


def test_time_limit_gives_unknown():
    pytest.importorskip("pyperplan")
    from btmc.pddl.planner import solve
    d, p = files("ferry", "p-10locs-5cars")
    r = solve(d, p, time_limit=0.5, search="bfs")
    assert r.status == "unknown" and r.plan is None
    assert r.message == "pyperplan found no plan within 0.5 s"


def test_without_pyperplan(monkeypatch):
    from btmc.pddl import planner
    monkeypatch.setitem(sys.modules, "pyperplan", None)
    r = planner.solve(*files("miconic", "s1-0"))
    assert r.status == "unknown" and "pip install 'btmc[planner]'" in r.message


def test_btmc_under_an_address_space_cap_still_plans():
    """btmc run under ``ulimit -v`` (a hard cap below the planner's 2 GB): the
    planner child is capped at the limit btmc has, never raised above it
    (that raise failed in preexec_fn: an internal error)."""
    pytest.importorskip("pyperplan")
    import resource
    import subprocess

    cap = 1536 << 20

    def limit():
        resource.setrlimit(resource.RLIMIT_AS, (cap, cap))

    d, p = files("blocksworld", "probBLOCKS-2-0")
    r = subprocess.run([sys.executable, "-m", "btmc", "check", "--pddl", d, p, "--no-progress"],
                       capture_output=True, text=True, preexec_fn=limit, timeout=300)
    assert r.returncode == 0, r.stderr
    assert "pyperplan (astar, shortest): 2 steps" in r.stdout
