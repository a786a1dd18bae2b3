"""Theorem 1's premises (spec section 6) decided on sets of states (BDDs),
for trees with few conditions and many nodes (PDDL), where one set operation
replaces thousands of solver queries.

:func:`premises` returns what :func:`btmc.premises.run` returns (a
:class:`~btmc.premises.PremiseReport`), with the same typed witnesses
(:mod:`btmc.results`): the step premises' ``validate`` and ``message`` are
those of :mod:`btmc.premises`, called with this checker in the place of
:class:`btmc.queries.Queries`.
The answers are exact: a check holds when its violation set is empty, and
every failing node (pair, for ``assumption-2``) gets a concrete witness that is
replayed on the explicit semantics (:mod:`btmc.semantics`) before it counts;
one that does not replay is an :class:`~btmc.errors.InternalError`.  The
unsat cores of ``goals`` and ``objective-acc`` stay Z3's job (a small query
over the literals and constraints once the BDDs found the conflict).

Per node ``k`` of action ``a``, with ``src = D and sel_k`` (a small set):

* reachable: ``src`` is not empty;
* acc-invariance: ``post_a(src) and not ACC_k`` is empty (Definition 8);
* assumption-1: ``src and AO and pre_a(not AO)`` is empty (one preimage per action);
* progress: no successor of ``src and AO`` is in ``F0`` or selects ``m < k``;
* deadlock: ``src and not pre_complete_a(true)`` is empty;
* assumption-2: the options ``P`` (entirely left of ``k``) that a successor of
  ``src`` runs in are on the root paths of the successors' selected nodes,
  which one relational product with a node-id relation ``SelId(x, y)`` gives;
  each is then decided exactly (``post_a(src and P fails) and P runs``).
"""

from __future__ import annotations

import time
from collections import Counter

import z3

from ..analysis import ao_formula
from ..errors import InternalError
from ..formula import And, Const, Iff, Implies, Not, Or, Var, fold
from ..premises import PREMISE_IDS, PremiseReport
from ..premises.assumptions import ASSUMPTION_1
from ..premises.deadlock import message as deadlock_message, witness as deadlock_witness
from ..premises.disturbances import NOT_REJECTED, REJECTED, UNKNOWN, DisturbanceResult
from ..premises.nonconflicting import ACC_INVARIANCE
from ..premises.progress import PROGRESS
from ..premises.words import core_names
from ..results import AccLists, WitnessText
from ..results import CheckResult, Failure, OptionRestart, StepWitness, UnsatCore
from ..semantics import bit_predicate, compiled, node_statuses
from ..tree import CONDITION, FAILURE, FALLBACK, RUNNING
from ..vocabulary import StepKind
from . import bdd_messages as msg
from .bdd_encode import Budget, OutOfBudget, SymTree

ORDER = PREMISE_IDS
MAX_CORE = 40                 # cores minimised by deletion up to this size (as btmc.queries)


class BddChecker(WitnessText):
    def __init__(self, tree, deadline: float | None = None, max_bytes: int | None = None, progress=None):
        self.tree, self.model = tree, tree.model
        self.t0 = time.monotonic()
        self.nodes = tree.action_nodes
        self.rank = {k: r for r, k in enumerate(self.nodes)}
        self.sym = SymTree(tree, Budget(deadline, max_bytes), id_bits=max(1, (len(self.nodes) - 1).bit_length()))
        self.sem = compiled(tree)
        self.progress = progress or (lambda *a: None)
        self.acc = AccLists(tree)
        self._ao_pred = None
        self._statuses: dict[int, tuple] = {}
        self.stats: Counter = Counter()
        self.live: list[int] = []
        self.src: dict[int, object] = {}
        self._post: dict[int, tuple] = {}
        self._options_on_path: dict[int, list[int]] = {}

    # -- the explicit semantics, for the witnesses ----------------------------------------
    def _ao(self, s: int) -> bool:
        """``AO(s)`` by the formula of Definition 9 (compiled on first use)."""
        if self._ao_pred is None:
            self._ao_pred = bit_predicate(self.model, ao_formula(self.tree))
        return self._ao_pred(s)

    # -- what the premises' validate / message read of a Queries ----------------------------
    def statuses(self, s: int):
        """:func:`btmc.semantics.node_statuses` of ``s`` (memoised)."""
        if s not in self._statuses:
            self._statuses[s] = node_statuses(self.tree, [s >> i & 1 for i in range(self.sem.n)])
        return self._statuses[s]

    # -- set helpers --------------------------------------------------------------------
    def step(self, k):
        return self.sym.steps[self.tree.act[k]]

    def post(self, k, src):
        st = self.step(k)
        return self.sym.post_complete(st, src), self.sym.post_continue(st, src)

    def post_of(self, k):
        if k not in self._post:
            self._post[k] = self.post(k, self.src[k])
        return self._post[k]

    def step_witness(self, k, src, target, kinds=(StepKind.COMPLETE, StepKind.CONTINUE)):
        """A concrete ``(s, s', step)``: ``s`` in ``src`` (states selecting
        ``k``), ``s'`` a successor of ``s`` by a step of ``k`` (of one of
        ``kinds``) in ``target``."""
        sym, st = self.sym, self.step(k)
        comp, cont = self.post(k, src)
        for step, succ in ((StepKind.COMPLETE, comp), (StepKind.CONTINUE, cont)):
            if step not in kinds:
                continue
            hit = succ & target
            if hit != sym.false:
                t = sym.pick_state(hit)
                back = sym.pre_complete(st, sym.state_cube(t)) if step == StepKind.COMPLETE else \
                    sym.pre_continue(st, sym.state_cube(t))
                s = sym.pick_state(src & back)
                return s, t, step
        return None

    def replay(self, cid, k, s, t, step, prop) -> None:
        """The witness is a step of ``k`` on the explicit semantics and ``prop(s, t)``."""
        sem = self.sem
        ok = sem.in_domain(s) and sem.select(s) == (RUNNING, k) and sem.step_ok(s, k, step, t) and prop(s, t)
        if not ok:
            raise InternalError("bdd %s witness for %s does not replay on the explicit semantics"
                                % (cid, self.tree.describe(k)))

    # -- the run ----------------------------------------------------------------------------
    def run(self) -> PremiseReport:
        checks: dict[str, CheckResult] = {}
        dead, disturbances, reach_done = [], {}, False
        try:
            dead = self.check_reachable()
            reach_done = True
            for cid in ORDER:
                checks[cid] = getattr(self, "check_" + cid.replace("-", "_"))()
            disturbances = self.check_disturbances()
        except (OutOfBudget, MemoryError, ValueError) as exc:
            if isinstance(exc, ValueError) and "NULL" not in str(exc):
                raise
            note = "bdd premises: %s" % (exc if isinstance(exc, OutOfBudget) else "CUDD ran out of memory")
            for cid in ORDER:
                if cid not in checks:
                    res = CheckResult(cid, undecided=["goals"] if cid == "goals" else list(self.live or self.nodes),
                                      note=note)
                    checks[cid] = res.finish()
            for e in self.model.disturbances:
                disturbances.setdefault(e.id, DisturbanceResult(e.id, UNKNOWN))
        self.stats.update(self.sym.stats())
        self.stats["seconds"] = round(time.monotonic() - self.t0, 3)
        return PremiseReport(checks, dead, disturbances, [] if reach_done else list(self.nodes), dict(self.stats))

    def _tick(self, n):
        if n % 256 == 0:
            self.sym.budget.check(self.sym.bdd)

    # -- reachable / dead (spec section 5) -----------------------------------------------------------
    def check_reachable(self) -> list[int]:
        sym = self.sym
        dead = []
        for n, k in enumerate(self.nodes):
            self._tick(n)
            src = sym.sel(k) & sym.D
            if src == sym.false:
                dead.append(k)
            else:
                self.src[k] = src
                self.live.append(k)
        self.progress("reachable", len(self.nodes), len(self.nodes))
        return dead

    # -- goals, objective-acc: BDD emptiness, Z3 for the core ----------------------------------------
    def check_goals(self) -> CheckResult:
        res = CheckResult("goals")
        sym = self.sym
        if sym.D & sym.lits(self.model.goals) == sym.false:
            core = self.core([("goal:" + str(g), g) for g in self.model.goals])
            w = UnsatCore(core=core_names(self.model, core), core_detail=self.core_detail(core))
            res.failures.append(Failure(None, None, w, msg.goals(self.model, core)))
        return res.finish()

    def check_objective_acc(self) -> CheckResult:
        res = CheckResult("objective-acc")
        sym = self.sym
        memo = {}
        for n, k in enumerate(self.live):
            self._tick(n)
            a = self.tree.action(k)
            key = (a.post, tuple(self.acc[k]))
            if key not in memo:
                memo[key] = sym.D & sym.lits(a.post) & sym.lits(self.acc[k]) != sym.false
            if memo[key]:
                continue
            named = [("post:" + str(l), l) for l in a.post]
            named += [("acc:" + str(l), l) for l in self.acc[k] if l not in a.post]
            core = self.core(named)
            w = UnsatCore(node=k, action=a.id, acc=[str(l) for l in self.acc[k]],
                          core=core_names(self.model, core), core_detail=self.core_detail(core))
            res.failures.append(Failure(k, a.id, w, msg.objective_acc(self.tree, k, self.acc[k], core)))
        return res.finish()

    def core(self, named) -> list[str]:
        """A minimal unsat core (by deletion, as btmc.queries) of the named
        literals and the constraints, from Z3; the BDDs said it is unsat."""
        self.stats["z3_core_queries"] += 1
        ctx = z3.Context()                      # its own context: the main one's terms stay as they are
        xs = {c: z3.Bool(c, ctx) for c in self.model.conditions}
        track = [(name, xs[l.cond] if l.positive else z3.Not(xs[l.cond])) for name, l in named]
        track += [("constraint:%d" % j, _z3(c.formula, xs, ctx)) for j, c in enumerate(self.model.constraints)]
        s = z3.SolverFor("QF_FD", ctx=ctx)
        for name, t in track:
            s.assert_and_track(t, z3.Bool(name, ctx))
        if s.check() != z3.unsat:
            raise InternalError("the BDDs found no state but Z3 found one (core query)")
        core = [str(c) for c in s.unsat_core()]
        if len(core) <= MAX_CORE:
            by_name = dict(track)
            keep = list(core)
            for name in list(core):
                trial = [m for m in keep if m != name]
                s2 = z3.SolverFor("QF_FD", ctx=ctx)
                s2.add(*[by_name[m] for m in trial])
                if s2.check() == z3.unsat:
                    keep = trial
            core = keep
        return core

    # -- per-node transition checks -----------------------------------------------------------------
    def _per_node(self, premise, violation) -> CheckResult:
        """``violation(k)`` -> (source set, target set[, step kinds]) whose step
        witness is a counterexample, or None when the node holds.  The
        witness is the premise's own ``validate`` on the explicit semantics
        (None there: the BDDs and the semantics disagree, a bug)."""
        res = CheckResult(premise.id)
        for n, k in enumerate(self.live):
            self._tick(n)
            v = violation(k)
            if v is None:
                continue
            found = self.step_witness(k, *v)
            if found is None:
                continue
            s, t, step = found
            w = premise.validate(self, k, s, t, step)
            self.replay(premise.id, k, s, t, step, lambda s_, t_: w is not None)
            res.failures.append(Failure(k, self.tree.action(k).id, w, premise.message(self, k, w)))
            self.progress(premise.id, n + 1, len(self.live))
        return res.finish()

    def check_acc_invariance(self) -> CheckResult:
        sym = self.sym

        def violation(k):
            bad = ~sym.lits(self.acc[k])
            comp, cont = self.post_of(k)
            return (self.src[k], bad) if (comp | cont) & bad != sym.false else None

        return self._per_node(ACC_INVARIANCE, violation)

    def check_assumption_1(self) -> CheckResult:
        sym = self.sym
        bad_of = {}

        def violation(k):
            a = self.tree.act[k]
            if a not in bad_of:
                st = sym.steps[a]
                bad_of[a] = sym.AO & (sym.pre_complete(st, ~sym.AO) | sym.pre_continue(st, ~sym.AO))
            src = self.src[k] & bad_of[a]
            return (src & sym.AO, ~sym.AO) if src != sym.false else None

        return self._per_node(ASSUMPTION_1, violation)

    def check_progress(self) -> CheckResult:
        sym = self.sym

        def violation(k):
            src = self.src[k] & sym.AO
            if src == sym.false:
                return None
            comp, cont = self.post(k, src)
            succ = comp | cont
            if succ & sym.F0 != sym.false:
                return src, sym.F0
            lower = [m for m in self.selected_nodes(succ) if m < k]
            if lower:
                return src, sym.sel(min(lower))
            if comp & sym.sel(k) != sym.false:          # completed, and selected again
                return src, sym.sel(k), (StepKind.COMPLETE,)
            return None
        return self._per_node(PROGRESS, violation)

    def check_deadlock(self) -> CheckResult:
        res = CheckResult("deadlock")
        sym = self.sym
        blocked = {}
        for n, k in enumerate(self.live):
            self._tick(n)
            a = self.tree.act[k]
            if a not in blocked:
                blocked[a] = ~sym.pre_complete(sym.steps[a], sym.true)
            hit = self.src[k] & blocked[a]
            if hit == sym.false:
                continue
            s = sym.pick_state(hit)
            if not (self.sem.in_domain(s) and self.sem.select(s) == (RUNNING, k)) or self.sem.complete_successors(s, k):
                raise InternalError("bdd deadlock witness for %s does not replay" % self.tree.describe(k))
            w = deadlock_witness(self, k, s)
            res.failures.append(Failure(k, self.tree.action(k).id, w, deadlock_message(self, k, w)))
        return res.finish()

    # -- assumption-2 ---------------------------------------------------------------------------------
    def _sel_id(self):
        """``SelId(x, y)``: ``y`` is the rank of the action node the tick selects in ``x`` (in ``D``)."""
        if not hasattr(self, "_selid"):
            sym = self.sym
            u = sym.false
            for n, k in enumerate(self.live):
                self._tick(n)
                r = self.rank[k]
                u |= sym.bdd.cube({y: bool(r >> j & 1) for j, y in enumerate(sym.yname)}) & self.src[k]
            self._selid = u
        return self._selid

    def selected_nodes(self, states) -> list[int]:
        """The action nodes the tick selects in some state of ``states``:
        one relational product with ``SelId``, then its (few) minterms."""
        from dd import cudd
        sym = self.sym
        ids = cudd.and_exists(self._sel_id(), states, sym.xname)
        out = []
        for d in sym.bdd.pick_iter(ids, care_vars=set(sym.yname)):
            out.append(self.nodes[sum(1 << j for j, y in enumerate(sym.yname) if d[y])])
        return sorted(out)

    def options_on_path(self, m: int) -> list[int]:
        """Children of Fallbacks, other than conditions, on ``m``'s root path."""
        if m not in self._options_on_path:
            tree = self.tree
            self._options_on_path[m] = [i for i in tree.path(m)[1:]
                                        if tree.kind[tree.parent[i]] == FALLBACK and tree.kind[i] != CONDITION]
        return self._options_on_path[m]

    def check_assumption_2(self) -> CheckResult:
        """Spec section 6: for each option ``P`` and each reachable ``k`` outside
        ``P``: while the tick reaches ``P`` and ``P`` fails, a step of ``k`` must
        not make the tick reach ``P`` with ``P`` running.  ``k`` left of ``P``
        cannot hold (the tick stops at ``k`` first), so ``P`` lies entirely
        left of ``k``, and ``P`` runs in the successor only if it is on the
        root path of the node selected there."""
        res = CheckResult("assumption-2")
        sym, tree = self.sym, self.tree
        pairs = tested = 0
        for n, k in enumerate(self.live):
            self._tick(n)
            comp, cont = self.post_of(k)
            cands = set()
            for m in self.selected_nodes(comp | cont):
                cands.update(P for P in self.options_on_path(m) if P + tree.size[P] - 1 < k)
            for P in sorted(cands):
                tested += 1
                src = self.src[k] & sym.failing(P)
                if src == sym.false:
                    continue
                found = self.step_witness(k, src, sym.running_in(P))
                if found is None:
                    continue
                s, t, step = found
                self.replay("assumption-2", k, s, t, step, lambda s_, t_: self._a2_holds(P, s_, t_))
                w = self.witness(k, s, t, step, OptionRestart, option=P, option_label=tree.label(P))
                res.failures.append(Failure(k, tree.action(k).id, w, msg.assumption_2(self, P, k, w)))
                pairs += 1
            self.progress("assumption-2", n + 1, len(self.live))
        res.failures.sort(key=lambda f: (f.witness.option, f.node))
        res.note = "%d option/action pairs decided on sets of states (%d failing)" % (tested, pairs)
        self.stats["assumption2_pairs"] = tested
        return res.finish()

    def _a2_holds(self, P, s, t) -> bool:
        (st_s, reach_s), (st_t, reach_t) = self.statuses(s), self.statuses(t)
        return reach_s[P] and st_s[P] == FAILURE and reach_t[P] and st_t[P] == RUNNING

    # -- disturbances (robustness report) -----------------------------------------------------------
    def check_disturbances(self) -> dict:
        sym, sem = self.sym, self.sem
        out = {}
        for e in self.model.disturbances:
            effect = {sym.xname[self.model.index[l.cond]]: l.positive for l in e.effect}
            after = sym.bdd.let(effect, sym.D & ~sym.AO)
            bad = sym.D & sym.AO & sym.formula(e.when) & after
            if bad == sym.false:
                out[e.id] = DisturbanceResult(e.id, REJECTED)
                continue
            s = sym.pick_state(bad)
            t = sem.disturb(s, e)
            if t is None or not self._ao(s) or self._ao(t):
                raise InternalError("bdd disturbance witness for %s does not replay" % e.id)
            out[e.id] = DisturbanceResult(e.id, NOT_REJECTED, StepWitness(self.describe_state(s), self.describe_state(t)),
                                          msg.disturbance(self, e, s, t))
        return out


def _z3(f, xs, ctx):
    def combine(node, k):
        if isinstance(node, Var):
            return xs[node.name]
        if isinstance(node, Const):
            return z3.BoolVal(node.value, ctx)
        if isinstance(node, Not):
            return z3.Not(k[0])
        if isinstance(node, And):
            return z3.And(k) if k else z3.BoolVal(True, ctx)
        if isinstance(node, Or):
            return z3.Or(k) if k else z3.BoolVal(False, ctx)
        if isinstance(node, Implies):
            return z3.Implies(k[0], k[1])
        assert isinstance(node, Iff)
        return k[0] == k[1]
    return fold(f, combine)


def premises(tree, deadline: float | None = None, max_bytes: int | None = None, progress=None) -> PremiseReport:
    """The premises, dead nodes and disturbance report on BDDs (module
    docstring); ``stats`` holds the BDD statistics."""
    try:
        checker = BddChecker(tree, deadline, max_bytes, progress)
    except (OutOfBudget, MemoryError, ValueError) as exc:
        if isinstance(exc, ValueError) and "NULL" not in str(exc):
            raise
        note = "bdd premises: %s" % (exc if isinstance(exc, OutOfBudget) else "CUDD ran out of memory")
        nodes = tree.action_nodes
        checks = {cid: CheckResult(cid, undecided=["goals"] if cid == "goals" else list(nodes), note=note).finish()
                  for cid in ORDER}
        return PremiseReport(checks, [], {e.id: DisturbanceResult(e.id, UNKNOWN) for e in tree.model.disturbances},
                             list(nodes), {"note": note})
    return checker.run()


def disturbances(tree, deadline: float | None = None, max_bytes: int | None = None) -> dict:
    """The disturbance report alone (spec section 6, ``disturbance``): for each
    ``e``, ``rejected`` when ``D and AO and when_e`` implies ``AO(e(s))`` (with
    ``e(s)`` in ``D``), else ``not rejected`` with a replayed witness
    (``unknown`` when the budget runs out)."""
    try:
        return BddChecker(tree, deadline, max_bytes).check_disturbances()
    except (OutOfBudget, MemoryError, ValueError) as exc:
        if isinstance(exc, ValueError) and "NULL" not in str(exc):
            raise
        return {e.id: DisturbanceResult(e.id, UNKNOWN) for e in tree.model.disturbances}
