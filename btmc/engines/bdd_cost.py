"""What a check will cost, before it runs: which closed-loop engine
(explicit tables, BDD fixpoints, or guided search plus bounded model checking)
and which premise checker (BDDs or Z3) to use, and whether the regions of
attraction are cheap enough to compute by default.

:func:`estimate` predicts seconds from a few numbers of the tree, read in
linear time (no BDD, no solver), with constants fitted by
``benchmarks/bdd_calibrate.py --fit`` on this machine (the data:
``benchmarks/results/bdd_calibrate.jsonl``; the fit is good to a factor of
about 2, 5 at worst, which is enough to choose):

* explicit engine: ``2^n`` states times the subtree shapes (the tables) and
  times the longest run counter (the pair graph), linearly;
* bdd engine: fixpoint rounds (at most ``sum tau``) times the partitions of
  the transition relation (one per action, one per node of an action with
  ``changes``), and a power of ``n`` (how BDD sizes grow);
* bdd premises: a power of tree nodes times ``n`` (a few set operations per
  node, on BDDs over ``n`` variables);
* Z3 premises: linear in the tree nodes and in Assumption 2's candidate
  pairs (an option that reads a condition an action node writes).

:func:`probe` measures instead: it builds the BDDs under a short deadline,
runs a few fixpoint rounds and a sample of the per-node premise work, and
extrapolates.  Either way the engines keep their own deadlines: an estimate
decides what to try, never what holds.
"""

from __future__ import annotations

import math
import time

from ..readers import options_of, reader_counts
from ..tree import Tree
from .tables import EXPLICIT_MAX_CONDITIONS

# fitted by benchmarks/bdd_calibrate.py --fit (see the module docstring)
LINEAR = {        # seconds = c0 + sum c_i * x_i (weighted by 1/seconds: relative errors)
    "explicit": (0.0593, {"states_shapes": 7.84e-08, "state_pairs": 3.23e-07}),
    "z3_premises": (0.0434, {"nodes": 0.00103, "a2_candidates": 9.49e-07}),
}
POWER = {         # seconds = exp(c0) * prod x_i ** c_i
    "bdd": (-12.1, {"rounds_partitions": 0.818, "n": 1.17}),
    "bdd_premises": (-9.5, {"nodes_n": 0.841}),
}
FLOOR = 0.02
REGIONS_AUTO_SECONDS = 3.0            # --regions auto: compute them when predicted within this
EXPLICIT_PREFERRED_S = 1.0            # the explicit engine while predicted within this (or cheapest)
BDD_PREMISES_RATIO = 0.5              # BDD premises when predicted at most this times Z3's ...
BDD_PREMISES_MIN_S = 5.0              # ... and Z3's is predicted above this (small models keep Z3's witnesses)


def features(tree: Tree) -> dict:
    """The numbers the cost model reads (linear in the tree)."""
    model = tree.model
    n = len(model.conditions)
    nodes = tree.action_nodes
    taus = [tree.action(k).duration for k in nodes] or [1]
    acts = {tree.act[k] for k in nodes}
    per_node = sum(1 for k in nodes if tree.action(k).changes and tree.action(k).duration >= 2)
    readers = reader_counts(tree, _leaf_reads(tree), n)     # options whose subtree reads condition c
    options = len(options_of(tree))
    a2 = sum(readers[model.index[c]] for k in nodes for c in tree.action(k).writes)
    return {"n": n, "nodes": len(tree), "shapes": len(set(tree.shapes())), "action_nodes": len(nodes),
            "actions": len(acts), "partitions": len(acts) + per_node, "sum_tau": tree.sum_tau,
            "max_tau": max(taus), "options": options, "a2_candidates": a2,
            "constraints": len(model.constraints)}


def _leaf_reads(tree: Tree):
    """The bit mask of the conditions a condition leaf reads (a pruned leaf:
    its And-Or formula's too), as a function of the leaf."""
    from ..formula import Var, fold
    idx = tree.model.index
    memo: dict = {}

    def reads(i: int) -> int:
        m = 1 << tree.cond[i]
        if i in tree.ao_override:
            m |= fold(tree.ao_override[i], lambda node, kids: (1 << idx[node.name]) if isinstance(node, Var)
                      else _or(kids), memo)
        return m
    return reads


def _or(xs) -> int:
    out = 0
    for x in xs:
        out |= x
    return out


def _predict(kind: str, x: dict) -> float:
    if kind in LINEAR:
        c0, coeff = LINEAR[kind]
        return max(FLOOR, c0 + sum(c * x[name] for name, c in coeff.items()))
    c0, coeff = POWER[kind]
    log = c0 + sum(c * math.log(max(1.0, x[name])) for name, c in coeff.items())
    return max(FLOOR, math.exp(min(log, 700.0)))


def model_inputs(f: dict) -> dict:
    """The cost model's inputs from :func:`features`: ``2^n`` times the
    shapes (the explicit tables) and times the longest counter (its pairs);
    fixpoint rounds (at most ``sum tau``) times partitions; tree nodes times
    conditions (the per-node set operations on BDDs over ``n`` variables)."""
    states = float(2 ** min(f["n"], 1000))
    return {"states_shapes": states * f["shapes"], "state_pairs": states * f["max_tau"],
            "rounds_partitions": f["sum_tau"] * f["partitions"], "n": f["n"], "nodes": f["nodes"],
            "nodes_n": f["nodes"] * f["n"], "a2_candidates": f["a2_candidates"]}


def estimate(tree: Tree, budget_s: float | None = None) -> dict:
    """Predicted seconds of each way to check ``tree`` and what to use:
    ``engine`` (explicit | bdd | symbolic), ``premises`` (bdd | z3) and
    ``regions`` (compute them by default: predicted within
    :data:`REGIONS_AUTO_SECONDS` by the engine chosen).  ``budget_s``: the
    seconds the engine may take (default: no limit)."""
    f = features(tree)
    x = model_inputs(f)
    out = dict(f)
    explicit_s = _predict("explicit", x) if explicit_fits(tree) else math.inf
    out.update(explicit_s=explicit_s, bdd_s=_predict("bdd", x), bdd_premises_s=_predict("bdd_premises", x),
               z3_premises_s=_predict("z3_premises", x))
    _choose(out, budget_s)
    return out


def explicit_fits(tree: Tree) -> bool:
    """The explicit engine's tables can hold the state space at all: at most
    :data:`~btmc.engines.tables.EXPLICIT_MAX_CONDITIONS` conditions, at most
    ``EXPLICIT_MAX_PAIRS`` (state, counter) pairs, durations at most
    ``EXPLICIT_MAX_DURATION`` (:mod:`btmc.engines.explicit`)."""
    from .explicit import EXPLICIT_MAX_DURATION, EXPLICIT_MAX_PAIRS, explicit_pairs_estimate
    return (len(tree.model.conditions) <= EXPLICIT_MAX_CONDITIONS
            and explicit_pairs_estimate(tree) <= EXPLICIT_MAX_PAIRS
            and max([tree.action(k).duration for k in tree.action_nodes] or [1]) <= EXPLICIT_MAX_DURATION)


def _choose(out: dict, budget_s: float | None) -> None:
    """The engine (explicit while it is cheap or cheapest: its counterexamples
    are the reference ones; else bdd; else, past the budget, guided search and
    BMC), whether regions come by default, the premise checker, and the
    reason for the engine in words (``reason``)."""
    explicit_s, bdd_s = out["explicit_s"], out["bdd_s"]
    engine = "explicit" if explicit_s <= max(EXPLICIT_PREFERRED_S, bdd_s) else "bdd"
    best = explicit_s if engine == "explicit" else bdd_s
    if engine == "explicit":
        reason = ("explicit predicted %s, %s; bdd %s" % (
            _secs(explicit_s), "within %g s" % EXPLICIT_PREFERRED_S if explicit_s <= EXPLICIT_PREFERRED_S
            else "no slower than bdd", _secs(bdd_s)))
    elif math.isinf(explicit_s):
        reason = "the explicit tables cannot hold %d conditions; bdd predicted %s" % (out["n"], _secs(bdd_s))
    else:
        reason = "explicit predicted %s, bdd %s" % (_secs(explicit_s), _secs(bdd_s))
    if budget_s is not None and best > budget_s:
        engine = "symbolic"
        reason = ("explicit (%s) and bdd (%s) both predicted past the engine budget of %g s: guided search "
                  "and bounded model checking" % (_secs(explicit_s), _secs(bdd_s), budget_s))
    out["engine"], out["engine_s"], out["reason"] = engine, best, reason
    out["regions"] = best <= REGIONS_AUTO_SECONDS
    out["premises"] = _premises_choice(out)


def _secs(x: float) -> str:
    return "too large" if math.isinf(x) else "%.3g s" % x


def choice_json(est: dict) -> dict:
    """The part of an estimate ``btmc check --json`` reports (``stats.engine_choice``)."""
    pred = {k[:-2]: (None if math.isinf(est[k]) else float("%.3g" % est[k]))
            for k in ("explicit_s", "bdd_s", "bdd_premises_s", "z3_premises_s")}
    return {"engine": est["engine"], "reason": est["reason"], "regions": est["regions"],
            "premises": est["premises"], "predicted_s": pred}


def _premises_choice(out: dict) -> str:
    z3_s = out["z3_premises_s"]
    return "bdd" if z3_s > BDD_PREMISES_MIN_S and out["bdd_premises_s"] <= BDD_PREMISES_RATIO * z3_s else "z3"


def probe(tree: Tree, seconds: float = 2.0, rounds: int = 3, sample: int = 64) -> dict:
    """:func:`estimate`, with the bdd numbers measured: the BDDs built and
    ``rounds`` fixpoint rounds run under a deadline of ``seconds``, and the
    per-node premise work timed on ``sample`` action nodes, then extrapolated
    (rounds: ``sum tau`` at most, or the fixpoint if it settled already;
    premises: linearly in the action nodes).  A probe that runs out of time
    predicts at least ten times its budget."""
    from .bdd_encode import Budget, OutOfBudget, SymTree
    from .bdd_loop import ClosedLoop
    out = estimate(tree)
    t0 = time.monotonic()
    try:
        sym = SymTree(tree, Budget(t0 + seconds))
        loop = ClosedLoop(sym)
        built = time.monotonic() - t0
        care = loop.valid
        base = care & loop.run & loop.has_succ
        W = [loop.s0]
        t1 = time.monotonic()
        settled = False
        for _ in range(rounds):
            sym.budget.check(sym.bdd)
            nxt = W[0] | (base & ~loop.ex(care & ~W[-1]))
            if nxt == W[-1]:
                settled = True
                break
            W.append(nxt)
        per_round = (time.monotonic() - t1) / max(1, len(W) - 1)
        out["bdd_s"] = built + (per_round * (len(W) - 1) if settled else per_round * tree.sum_tau * 1.5)
        nodes = [k for k in tree.action_nodes][:sample]
        t2 = time.monotonic()
        for k in nodes:
            st = sym.steps[tree.act[k]]
            src = sym.sel(k) & sym.D
            sym.post_complete(st, src) | sym.post_continue(st, src)
        per_node = (time.monotonic() - t2) / max(1, len(nodes))
        out["bdd_premises_s"] = built + 8 * per_node * len(tree.action_nodes)
        out["probe_s"] = round(time.monotonic() - t0, 3)
        out["peak_nodes"] = sym.stats()["peak_nodes"]
    except (OutOfBudget, MemoryError, ValueError) as exc:
        if isinstance(exc, ValueError) and "NULL" not in str(exc):
            raise
        out["bdd_s"] = max(out["bdd_s"], 10 * seconds)
        out["bdd_premises_s"] = max(out["bdd_premises_s"], 10 * seconds)
        out["probe_s"] = round(time.monotonic() - t0, 3)
    _choose(out, None)
    return out
