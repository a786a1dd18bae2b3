"""One run of ``btmc check``: the premises of Theorem 1, the convergence
check, the verdict (docs/spec.md section 7) and its JSON form
(docs/check-json.md).

Convergence is decided

* by Theorem 1 when every premise holds (``"by": "theorem-1"``: no state
  search), the explicit engine also running when the model is small (it
  then reports the regions and confirms the theorem; ``confirm`` asks for an
  engine whatever the size);
* by an engine when a premise fails or is unknown (the premises are
  sufficient, not necessary).  ``--engine auto`` picks it by predicted cost
  (:func:`btmc.engines.bdd_cost.estimate`): the explicit tables while they are
  cheap, the BDD fixpoints where the tables would be too large or slower,
  guided search and bounded model checking only where both are predicted
  past the engine budget (or the BDDs run out of memory).  The choice and
  its reason are ``stats.engine_choice``; ``--regions auto`` computes the
  regions where the chosen engine is predicted cheap.

The premises are decided by Z3 (:mod:`btmc.premises`), or on BDDs
(:mod:`btmc.engines.bdd_premises`) where Z3 is predicted slow and the BDDs
cheap; ``from-initial`` by the explicit search (:mod:`btmc.initial`), or on
BDDs (:mod:`btmc.engines.bdd_initial`) where the search has too many pairs.

A disagreement between Theorem 1 and an engine is an :class:`InternalError`.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

from . import premises, trace
from .analysis import ao_formula
from .engines import Convergence
from .engines import bdd_cost, bmc, explicit, guided
from .errors import InternalError
from .premises import PREMISE_IDS
from .premises.disturbances import DisturbanceResult
from .queries import Budget
from .results import CheckResult, Failure, RunWitness
from .semantics import bit_predicate, compiled
from .tree import Tree
from .vocabulary import Status, Verdict

CHECK_IDS = PREMISE_IDS + ("convergence",)
REGIONS_AUTO_MAX_PAIRS = 2_000_000      # above: guided search first when a premise failed
REGIONS_ONLY_FACTOR = 2                 # a regions-only run gets this times its predicted seconds,
REGIONS_ONLY_MIN_S = 1.0                # and at least this
FROM_INITIAL_EXPLICIT_PAIRS = 500_000   # auto: the explicit search up to here, then BDDs
TELEO_AUTO_MAX = 100      # action nodes; the teleo-reactive report is quadratic in them (200 rows: 10 s)


@dataclass
class Options:
    timeout: float | None = None
    time_budget: float | None = None
    engine: str = "auto"              # auto | explicit | symbolic | bdd
    premises: str = "auto"            # auto | z3 | bdd: who decides Theorem 1's premises
    confirm: bool = False
    regions: str = "auto"             # auto | always | never
    engine_budget: float | None = 300.0   # seconds for the symbolic engine (None: no limit)
    teleo_reactive: str = "never"     # auto | always | never: the Section IV-D report
    verdict: str = "auto"             # auto (from-initial when the model has `initial`) | region
    jobs: int = 1                     # worker processes for the per-node queries (btmc check --jobs)
    solver_factory: object = None
    progress: object = None


@dataclass
class Report:
    """Everything one run found: the checks by id, the engine's result, dead
    nodes, disturbances, statistics, and the verdict derived from them."""

    tree: Tree
    checks: dict[str, CheckResult]
    convergence: Convergence | None
    dead_nodes: list[int]
    disturbances: dict[str, DisturbanceResult]
    stats: dict = field(default_factory=dict)
    seconds: float = 0.0
    teleo: list | None = None         # teleo-reactive rows (btmc.flatten), when asked for
    basis: str = "region"             # what the verdict is about: region (goals..convergence) | from-initial
    not_backchained: list = field(default_factory=list)   # btmc.deviations.backchain_deviations

    @property
    def check_ids(self) -> tuple[str, ...]:
        """The checks of this run, in report order."""
        return CHECK_IDS + (("from-initial",) if "from-initial" in self.checks else ())

    @property
    def verdict(self) -> Verdict:
        """docs/spec.md section 7: from the region-wide checks, or with
        ``initial`` from ``from-initial`` alone."""
        ids = ("from-initial",) if self.basis == "from-initial" else CHECK_IDS
        return _verdict([self.checks[c].status for c in ids])

    def to_json(self) -> dict:
        t = self.tree
        conv = self.convergence
        out = {
            "model": t.model.name, "file": t.model.path, "verdict": self.verdict,
            "tree": {"nodes": len(t), "action_nodes": t.action_count,
                     "conditions": len(t.model.conditions), "sum_tau": t.sum_tau},
            "checks": {c: self.checks[c].to_json() for c in self.check_ids},
            "disturbances": {k: v.status for k, v in self.disturbances.items()},
            "disturbance_witnesses": {k: {"witness": v.witness.to_json(), "message": v.message}
                                      for k, v in self.disturbances.items() if v.witness is not None},
            "dead_nodes": self.dead_nodes,
            "regions": conv.regions.to_json() if conv and conv.regions else None,
            "roa_examples": conv.roa_examples if conv else [],
            "recursion": [{"node": r.node, "literal": str(r.literal), "ppa_path": list(r.ppa_path)}
                          for r in t.recursion],
            "teleo_reactive": None if self.teleo is None else {
                str(s): [r.node for r in self.teleo if r.status == s] for s in Status},
            "not_backchained": self.not_backchained,
            "stats": self.stats, "seconds": round(self.seconds, 3),
        }
        if "from-initial" in self.checks:        # a model with `initial` (docs/spec.md section 6b)
            out["verdict_of"] = self.basis
            out["region_verdict"] = _verdict([self.checks[c].status for c in CHECK_IDS])
        return out


def _verdict(statuses) -> Verdict:
    if Status.FAILS in statuses:
        return Verdict.VIOLATED
    return Verdict.VERIFIED if all(s == Status.HOLDS for s in statuses) else Verdict.UNKNOWN


def run(tree: Tree, opts: Options | None = None) -> Report:
    """Decide every check on ``tree`` (docs/spec.md sections 6 and 7)."""
    opts = opts or Options()
    t0 = time.monotonic()
    budget = Budget(opts.timeout, opts.time_budget)
    choice = bdd_cost.estimate(tree, opts.engine_budget)
    found = _premises(tree, opts, budget, choice)
    checks = dict(found.checks)
    statuses = [checks[c].status for c in PREMISE_IDS]
    conv_result, conv = _convergence(tree, statuses, opts, budget, witness_seeds(tree, checks), choice)
    checks["convergence"] = conv_result
    stats = dict(found.stats)
    stats["engine"] = conv.engine if conv else None
    stats["engine_choice"] = _choice_stats(choice, opts)
    if getattr(conv, "stats", None):
        stats["bdd"] = conv.stats
    if tree.model.initial is not None:
        checks["from-initial"] = from_initial(tree, opts, budget)
    report = Report(tree, checks, conv, found.dead_nodes, found.disturbances, stats, time.monotonic() - t0,
                    basis=_basis(tree, opts))
    from .deviations import backchain_deviations, backchained_shape
    report.not_backchained = backchain_deviations(tree)
    # the flattened form selects like the tree only on trees of Algorithm 1's shape
    if backchained_shape(tree) and (opts.teleo_reactive == "always" or (
            opts.teleo_reactive == "auto" and len(tree.action_nodes) <= TELEO_AUTO_MAX)):
        from .flatten import teleo_reactive
        live = [k for k in tree.action_nodes if k not in set(report.dead_nodes)]
        report.teleo = teleo_reactive(tree, live, timeout_ms=int(opts.timeout * 1000) if opts.timeout else None)
    return report


def _premises(tree, opts: Options, budget: Budget, choice: dict):
    """Theorem 1's premises by Z3, or on BDDs (``--premises bdd``, or auto
    where the cost model predicts Z3 slow and the BDDs at most half of it)."""
    if opts.premises == "bdd" or (opts.premises == "auto" and choice["premises"] == "bdd"
                                  and opts.solver_factory is None):
        from .engines.bdd_premises import premises as bdd_premises
        found = bdd_premises(tree, budget.deadline, progress=opts.progress)
        found.stats = {"premises": "bdd", "bdd_premises": found.stats}
        return found
    return premises.run(tree, budget, opts.solver_factory, opts.progress, jobs=opts.jobs)


def _choice_stats(choice: dict, opts: Options) -> dict:
    out = bdd_cost.choice_json(choice)
    if opts.engine != "auto":
        out["engine"], out["reason"] = opts.engine, "--engine %s" % opts.engine
    if opts.premises != "auto":
        out["premises"] = opts.premises
    return out


def _basis(tree, opts: Options) -> str:
    return "from-initial" if tree.model.initial is not None and opts.verdict != "region" else "region"


def from_initial(tree, opts: Options, budget: Budget) -> CheckResult:
    """docs/spec.md section 6b on the states reachable from ``initial``."""
    from . import initial
    deadline = budget.deadline
    if opts.engine_budget is not None:
        own = time.monotonic() + opts.engine_budget
        deadline = own if deadline is None else min(deadline, own)
    built = isinstance(tree, Tree)               # a LazyTree has no BDD encoding: the search only
    if built and opts.engine == "bdd":
        from .engines import bdd_initial
        return bdd_initial.check(tree, deadline, opts.progress)
    auto = built and opts.engine == "auto"
    res = initial.check(tree, deadline, opts.progress,
                        max_pairs=FROM_INITIAL_EXPLICIT_PAIRS if auto else initial.MAX_PAIRS)
    if auto and res.status == Status.UNKNOWN and "time budget" not in res.note:
        from .engines import bdd_initial             # too many start states or pairs to list one by one
        capped = res
        res = bdd_initial.check(tree, deadline, opts.progress)
        if res.status == Status.UNKNOWN and "pairs" in capped.note and (deadline is None or time.monotonic() < deadline):
            res = initial.check(tree, deadline, opts.progress)   # the BDDs ran out of memory: search on
    return res


def run_lazy(tree, opts: Options | None = None, reason: str = "") -> Report:
    """A model with ``initial`` whose whole tree is too large to build: the
    ``from-initial`` check on the implicit tree (:class:`btmc.lazy.LazyTree`),
    and every region-wide check ``unknown`` with the ``reason``."""
    opts = opts or Options()
    t0 = time.monotonic()
    checks = {}
    for cid in CHECK_IDS:
        res = CheckResult(cid, Status.UNKNOWN)
        res.note = reason
        checks[cid] = res
    checks["convergence"].bound = tree.sum_tau
    checks["from-initial"] = from_initial(tree, opts, Budget(opts.timeout, opts.time_budget))
    return Report(tree, checks, None, [], {}, {"engine": "lazy"}, time.monotonic() - t0,
                  basis=_basis(tree, opts))


def choose_engine(tree: Tree, engine: str, budget_s: float | None = None) -> str:
    """``engine``, or for ``auto`` the one :func:`btmc.engines.bdd_cost.estimate`
    predicts cheapest (explicit | bdd | symbolic)."""
    return engine if engine != "auto" else bdd_cost.estimate(tree, budget_s)["engine"]


def run_engine(tree: Tree, engine: str, budget: Budget, progress=None, seeds=(),
               engine_budget: float | None = None, auto: bool = False) -> Convergence:
    """The chosen engine (explicit | bdd | symbolic).  Before the symbolic
    one, a guided explicit search from ``seeds`` (witness states of failed
    premises) looks for a counterexample, which is much cheaper on large
    models.  ``auto``: the engine was chosen by cost; a bdd run that ends
    ``unknown`` with time left (memory) falls back to the symbolic one."""
    deadline = budget.deadline
    if engine_budget is not None:
        own = time.monotonic() + engine_budget
        deadline = own if deadline is None else min(deadline, own)
    if engine == "bdd":
        from .engines import bdd
        if auto and seeds and bdd_cost.estimate(tree)["bdd_s"] > bdd_cost.EXPLICIT_PREFERRED_S:
            found = guided.guided(tree, list(seeds))      # not cheap on BDDs: try the cheap search first
            if found.status == Status.FAILS:
                return found
        res = bdd.convergence(tree, deadline=deadline, progress=progress)
        if not (auto and res.status == Status.UNKNOWN and (deadline is None or time.monotonic() < deadline)):
            return res
        engine, first = "symbolic", res
    else:
        first = None
    if engine == "explicit":
        if auto and seeds and explicit.explicit_pairs_estimate(tree) > REGIONS_AUTO_MAX_PAIRS:
            found = guided.guided(tree, list(seeds))      # a large state space: try the cheap search first
            if found.status == Status.FAILS:
                return found
        return explicit.explicit(tree)
    if seeds:
        found = guided.guided(tree, list(seeds))
        if found.status == Status.FAILS:
            return found
    res = bmc.symbolic(tree, budget.timeout, deadline, progress)
    if res.status == Status.UNKNOWN and engine_budget is not None and (budget.deadline is None or deadline < budget.deadline):
        res.note += "; the symbolic engine's budget of %g s was spent (--engine-budget)" % engine_budget
    if first is not None and res.status == Status.UNKNOWN:
        res.note = "%s; then %s" % (first.note, res.note)
    return res


def witness_seeds(tree: Tree, checks: dict) -> list[int]:
    """States in ``D and AO`` taken from the witnesses of failed premises."""
    sem = compiled(tree)
    ao = bit_predicate(tree.model, ao_formula(tree))
    out = []
    for res in checks.values():
        for f in res.failures:
            for key in ("state", "next"):
                names = getattr(f.witness, key, None)
                if names is not None:
                    s = sem.state(names)
                    if s not in out and sem.in_domain(s) and ao(s):
                        out.append(s)
    return out


def _convergence(tree: Tree, premises: list[str], opts: Options, budget: Budget, seeds=(), choice=None):
    res = CheckResult("convergence")
    choice = choice or bdd_cost.estimate(tree, opts.engine_budget)
    all_hold = all(s == Status.HOLDS for s in premises)
    cheap = choice["regions"]                  # the chosen engine is predicted within REGIONS_AUTO_SECONDS
    want_engine = (not all_hold or opts.confirm or opts.regions == "always"
                   or (opts.regions == "auto" and cheap))
    conv = None
    if want_engine:
        auto = opts.engine == "auto"
        engine = choice["engine"] if auto else opts.engine
        if opts.regions == "always" and engine == "symbolic" and auto:
            engine = "bdd"                     # BMC computes no regions; the BDDs do, at any size
        engine_budget = opts.engine_budget
        if all_hold and not opts.confirm and opts.regions == "auto":   # only for the regions: a bad
            cap = max(REGIONS_ONLY_MIN_S, REGIONS_ONLY_FACTOR * choice["engine_s"])  # prediction costs little
            engine_budget = cap if engine_budget is None else min(engine_budget, cap)
        conv = run_engine(tree, engine, budget, opts.progress, seeds if not all_hold else (),
                          engine_budget, auto)
    if all_hold:
        res.status = Status.HOLDS
        res.by = "theorem-1"
        if conv is not None:
            if conv.status == Status.FAILS:
                raise InternalError(
                    "Theorem 1's premises all hold but the %s engine found a counterexample (%s): "
                    "this contradicts Theorem 1 and is a bug in btmc" % (conv.engine, conv.counterexamples[0].message))
            res.confirmed_by = conv.engine if conv.status == Status.HOLDS else None
    else:
        res.status = conv.status
        res.by = conv.engine
    if conv is not None:
        res.bound, res.longest = conv.bound, conv.longest
        for cx in conv.counterexamples:
            res.failures.append(Failure(None, None, RunWitness(cx, trace.to_json(cx, tree)), cx.message))
        if conv.status == Status.UNKNOWN and conv.note:
            res.note = conv.note
    else:
        res.bound, res.longest = tree.sum_tau, None
    return res, conv
