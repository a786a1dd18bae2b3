"""Real IPC problems checked from :init (issues 12 and 17), with no flag.

Each instance under tests/fixtures/pddl (sources in its README) is grounded as
``btmc check --pddl`` does (planner grounding, invariants, dead expansions
pruned), and the ``from-initial`` check of docs/spec.md section 6b decides it:

* the explicit search on the fly (btmc.initial) and the BDD fixpoint
  (btmc.engines.bdd_initial) agree on the status and the longest run;
* the witness run replays on the explicit semantics;
* a converging run is a plan: valid under PDDL semantics on the lifted
  operators (btmc.pddl.plan, independent of the grounding), and never
  shorter than pyperplan's shortest plan (A* with an admissible heuristic);
* a guard: a run that is not a plan, or a problem pyperplan proves
  unsolvable, never leaves the check ``holds``.
"""

from __future__ import annotations

import os

import pytest

from btmc import backchain, verdict
from btmc.engines import bdd_initial
from btmc.initial import check as explicit_initial
from btmc.lazy import LazyTree
from btmc.pddl import load_pddl
from btmc.pddl.plan import validate
from btmc.pddl.plans import attach
from btmc.trace import validate as replay
from btmc.vocabulary import Status, Verdict

from helpers import run_cli

FIX = os.path.join(os.path.dirname(os.path.abspath(__file__)), "fixtures", "pddl")

# (domain directory, problem file, the from-initial status): small instances of each domain
CASES = [
    ("blocksworld", "probBLOCKS-2-0.pddl", Status.HOLDS),
    ("blocksworld", "probBLOCKS-3-0.pddl", Status.FAILS),       # the Sussman-like stack: a lasso
    ("gripper", "prob-1ball.pddl", Status.HOLDS),
    ("gripper", "prob-2balls.pddl", Status.HOLDS),
    # the truck drives to the airport and back: loading needs it at pos1, the goal at apt1
    ("logistics", "probLOGISTICS-1city-1pkg.pddl", Status.FAILS),
    ("ferry", "p-2locs-1car.pddl", Status.HOLDS),
    ("hanoi", "pfile1.pddl", Status.HOLDS),
    ("hanoi", "pfile2.pddl", Status.HOLDS),      # from :init; region-wide it is violated
    # the lift goes up and down: boarding needs it at the origin, serving at the destination
    ("miconic", "s1-0.pddl", Status.FAILS),
    ("visitall", "problem02-half.pddl", Status.HOLDS),
]


def _tree(domain: str, problem: str):
    model = load_pddl(os.path.join(FIX, domain, "domain.pddl"), os.path.join(FIX, domain, problem))
    return backchain.build(model, prune_dead=True)


@pytest.mark.parametrize("domain,problem,status", CASES, ids=lambda x: str(x).replace(".pddl", ""))
def test_from_init_explicit_and_bdd_agree_and_the_run_is_a_plan(domain, problem, status):
    tree = _tree(domain, problem)
    e = explicit_initial(tree)
    b = bdd_initial.check(tree)
    assert e.status == status and b.status == status
    assert e.extra["initial_states"] == b.extra["initial_states"] == 1
    trace = (e.failures[0].witness.trace if e.failures else None)
    if status == Status.HOLDS:
        assert e.longest == b.longest
        plan = e.extra["run"]
        check = validate(tree.model.pddl.lifted, plan)
        assert check.valid, check.message
        assert all(step.startswith("(") for step in plan)      # PDDL form, (unstack c a)
    else:
        assert not replay(trace, tree) and trace.kind == "lasso" and b.failures


# instances whose trees are too large to build (10^5 to 10^10 nodes): decided on the implicit tree
IMPLICIT = [
    ("ferry", "p-10locs-5cars.pddl", Status.HOLDS, 31_210_169_016),
    ("hanoi", "pfile3.pddl", Status.FAILS, 49_439_628),
    ("blocksworld", "probBLOCKS-4-0.pddl", Status.FAILS, 481_698),
]


@pytest.mark.parametrize("domain,problem,status,nodes", IMPLICIT, ids=lambda x: str(x).replace(".pddl", ""))
def test_from_init_on_the_implicit_tree(domain, problem, status, nodes):
    """The implicit tree counts the tree btmc.treesize counts, and its run from
    :init is a PDDL run: each completed action applicable where it is taken
    (the lifted operators, independent of the grounding), the goal reached
    exactly when the check holds."""
    model = load_pddl(os.path.join(FIX, domain, "domain.pddl"), os.path.join(FIX, domain, problem))
    lazy = LazyTree(model, prune_dead=True)
    assert len(lazy) == backchain.tree_size(model, prune_dead=True)[0] == nodes
    res = explicit_initial(lazy)
    assert res.status == status
    run = res.extra["run"]
    check = validate(model.pddl.lifted, run)
    assert check.failed is None, check.message           # every step applicable
    assert check.valid == (status == Status.HOLDS)
    if status == Status.FAILS:
        trace = res.failures[0].witness.trace
        assert not replay(trace, lazy) and trace.kind in ("lasso", "absorbed")


def test_the_implicit_tree_decides_as_the_built_one():
    for domain, problem in [("gripper", "prob01.pddl"), ("blocksworld", "probBLOCKS-3-1.pddl")]:
        tree = _tree(domain, problem)
        built, lazy = explicit_initial(tree), explicit_initial(LazyTree(tree.model, prune_dead=True))
        assert (built.status, built.longest, built.extra["run"]) == (lazy.status, lazy.longest, lazy.extra["run"])
        assert built.extra["in_S0_AO"] == lazy.extra["in_S0_AO"]


def test_the_tree_s_plan_is_never_shorter_than_pyperplan_s():
    pytest.importorskip("pyperplan")
    tree = _tree("gripper", "prob-1ball.pddl")
    report = verdict.run(tree)
    attach(report)
    res = report.checks["from-initial"]
    assert res.status == Status.HOLDS and res.extra["plan"]["valid"]
    other = res.extra["planner"]
    assert other["status"] == "solved" and other["optimal"]
    assert res.extra["plan"]["length"] >= other["length"] >= 1


def test_a_run_that_is_not_a_plan_is_never_verified():
    tree = _tree("blocksworld", "probBLOCKS-2-0.pddl")
    report = verdict.run(tree)
    res = report.checks["from-initial"]
    assert res.status == Status.HOLDS and report.verdict == Verdict.VERIFIED
    res.extra["run"] = list(reversed(res.extra["run"]))          # (stack a b) before (pick-up a)
    attach(report, planner=False)
    assert res.status == Status.UNKNOWN and report.verdict != Verdict.VERIFIED
    assert "not a valid plan under PDDL semantics" in res.note


def test_cli_prints_the_plan_and_the_planner_line(capsys):
    pytest.importorskip("pyperplan")
    d = os.path.join(FIX, "blocksworld")
    rc, out, err = run_cli(capsys, "check", "--pddl", os.path.join(d, "domain.pddl"),
                           os.path.join(d, "probBLOCKS-2-0.pddl"), "--no-progress")
    assert rc == 0, err
    assert "the tree's plan: 2 steps, valid under PDDL semantics; pyperplan (astar, shortest): 2 steps" in out
    rc, out, _ = run_cli(capsys, "check", "--pddl", os.path.join(d, "domain.pddl"),
                         os.path.join(d, "probBLOCKS-2-0.pddl"), "--no-progress", "--no-planner")
    assert rc == 0 and "the tree's plan: 2 steps, valid under PDDL semantics\n" in out and "pyperplan" not in out
