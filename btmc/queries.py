"""The query engine of the premises: Z3 solving, batching, views, reachability.

Every premise (:mod:`btmc.premises`) is an unsatisfiability question: it
holds when its violation formula is unsatisfiable over states in ``D``.  For
each query btmc asks a *local* version first (:class:`btmc.encode.View`: the
parts of the tree a step cannot affect are abstracted, which only adds
states), then, when the local witness does not replay on the explicit
semantics, the exact formula of docs/spec.md.  So:

* ``holds`` is always an ``unsat`` answer (local or exact);
* ``fails`` is always a witness that replays on the explicit semantics
  (:mod:`btmc.semantics`) -- an exact witness that does not replay is an
  internal error;
* anything else (a timeout, the time budget) is ``unknown``, never ``holds``.

Batches, levels and the reachability of action nodes: docs/design.md.
"""

from __future__ import annotations

import re
import time
from collections import Counter

import z3

from .analysis import ao_formula
from .encode import Encoding, all_of, any_of, mask_of
from .query_jobs import parallel
from .views import View
from . import interrupt
from .errors import InternalError
from .results import AccLists, CheckResult, Failure, WitnessText
from .semantics import bit_predicate, compiled
from .tree import ACTION, CONDITION, RUNNING, SEQUENCE, Tree
from .vocabulary import Status, StepKind

HOLDS, FAILS, UNKNOWN = Status
BATCH = 256                            # items per batched query (measured: larger batches solve slower)
MAX_BATCHES = 8                        # ... unless that makes more batches than this
MAX_WEIGHT = 8192                      # ... and about this many abstracted subtrees + conditions read
                                       # (measured: 200 goals side by side, 124 queries in one batch
                                       # 104 s, in batches of 40 about 2 s each)


class Budget:
    """Per-call timeout and a global deadline (``--timeout``, ``--time-budget``)."""

    def __init__(self, timeout: float | None = None, time_budget: float | None = None):
        self.timeout = timeout
        self.deadline = None if time_budget is None else time.monotonic() + time_budget

    def remaining_ms(self) -> int | None:
        """Milliseconds for the next call; 0 when the budget is spent."""
        limits = []
        if self.timeout is not None:
            limits.append(self.timeout)
        if self.deadline is not None:
            limits.append(self.deadline - time.monotonic())
        if not limits:
            return None
        return max(0, int(min(limits) * 1000))


def default_solver(ctx: z3.Context) -> z3.Solver:
    return z3.SolverFor("QF_FD", ctx=ctx)


class Queries(WitnessText):
    """The solver side of the premises on one tree (built once per run).

    ``solver_factory(ctx)`` makes a solver per query (tests inject one that
    answers unknown); ``progress(check, done, total)`` is called as queries
    finish.
    """

    def __init__(self, tree: Tree, budget: Budget | None = None, solver_factory=None, progress=None,
                 jobs: int = 1):
        self.tree, self.model = tree, tree.model
        self.enc = Encoding(tree, interrupt.z3_context())     # its own context: answers never depend on what ran before; a signal interrupts it
        self.sem = compiled(tree)
        self.budget = budget or Budget()
        self.solver_factory = solver_factory or default_solver
        self.progress = progress or (lambda *a: None)
        self.nodes = tree.action_nodes
        self.acc = AccLists(tree)                        # ACC(k) (Lemma 2), computed when a query needs it
        self.stats: Counter = Counter()
        self.complete = z3.Bool("#complete", self.enc.ctx)
        self._views: dict[tuple[int, bool], View] = {}
        self._ao = bit_predicate(self.model, ao_formula(tree))
        self._when = {e.id: bit_predicate(self.model, e.when) for e in self.model.disturbances}
        self.reachable: dict[int, str] = {}          # node -> holds (reachable) | fails (dead) | unknown
        self._structure = None
        self.jobs = max(1, jobs)

    # -- solving ------------------------------------------------------------
    def solve(self, terms, track=None, kind="exact"):
        """``(result, model or unsat core)``; result is sat, unsat or unknown."""
        ms = self.budget.remaining_ms()
        self.stats["queries"] += 1
        self.stats[kind] += 1
        if ms == 0:
            self.stats["skipped"] += 1
            return "unknown", None
        s = self.solver_factory(self.enc.ctx)
        if ms is not None:
            s.set("timeout", max(1, ms))
        for t in terms:
            s.add(t)
        for name, t in track or ():
            s.assert_and_track(t, z3.Bool(name, self.enc.ctx))
        r = s.check()
        if r == z3.unsat:
            self.stats["unsat"] += 1
            return "unsat", [str(c) for c in s.unsat_core()] if track else None
        if r == z3.sat:
            self.stats["sat"] += 1
            return "sat", s.model()
        self.stats["unknown"] += 1
        return "unknown", None

    def decide_batch(self, cid: str, items: list, build, validate, levels=(False, True)) -> dict:
        """:meth:`decide` for many items at once: one query asks whether the
        violation of *any* item is satisfiable (``g_i -> violation_i``,
        ``g_1 or ... or g_n``).  Unsat proves every item; a model names one
        item, whose witness is validated before it is excluded and the query
        asked again (so every failing item is found).

        ``levels`` are the precisions tried in turn (``build(item, level)``,
        ``validate(item, model, level)``); the last must be exact (True).  An
        item whose witness does not replay at one level is batched again at
        the next; at the exact level that is an internal error.  An unknown
        answer splits the batch in halves, down to single items.  Returns
        item -> (status, witness).

        With ``jobs`` > 1 and enough items, the items are split between
        worker processes (:func:`btmc.query_jobs.parallel`); each decides its share the same
        way, so statuses and failing items are those of one process (the
        solver may pick other witnesses)."""
        if self.jobs > 1 and len(items) >= PARALLEL_MIN:
            return parallel(self, cid, items, BATCH, (build, validate, levels))
        out: dict = {}
        total = len(items)
        for depth, level in enumerate(levels):
            items = list(items)
            size = max(BATCH, -(-len(items) // MAX_BATCHES))
            work = [items[i:i + size] for i in range(0, len(items), size)][::-1]
            refine = []
            while work:
                batch = work.pop()
                if batch:
                    refine += self._batch(cid, batch, build, validate, level, out, work, total)
            if level is True and refine:
                raise InternalError("the solver's witness for an exact query does not replay on the "
                                    "explicit semantics (encoding bug)")
            items = refine
            if not items:
                break
        return out

    def _batch(self, cid, batch, build, validate, level, out, work, total) -> list:
        """One batched query (see :meth:`decide_batch`); returns the items to
        refine at the next level."""
        refine = []
        ms = self.budget.remaining_ms()
        if ms == 0:
            for item in batch:
                out[item] = (UNKNOWN, None)
            return refine
        guards = {}
        solver = self.solver_factory(self.enc.ctx)
        if ms is not None:
            solver.set("timeout", max(1, ms))
        side: dict[int, z3.BoolRef] = {}
        weight = 0
        for n, item in enumerate(batch):
            if weight > MAX_WEIGHT:                  # large queries: the rest goes into another batch
                work.append(batch[n:])
                batch = batch[:n]
                break
            g = z3.Bool("#g%d" % n, self.enc.ctx)
            terms, view = build(item, level)
            weight += len(view.abstracted) + view.leaf_vars.bit_count()
            guards["#g%d" % n] = item
            solver.add(z3.Implies(g, all_of(terms, self.enc)))
            for i in view.abstracted:
                sh = self.enc.shape[i]
                if sh in self.enc.side:
                    side[sh] = self.enc.side[sh]
        for t in self.domain() + list(side.values()):
            solver.add(t)
        solver.add(any_of([z3.Bool(name, self.enc.ctx) for name in guards], self.enc))
        left = dict(guards)
        while left:
            self.stats["queries"] += 1
            self.stats["batch"] += 1
            r = solver.check()
            if r == z3.unsat:
                self.stats["unsat"] += 1
                self.stats["proved"] += len(left)
                for item in left.values():
                    out[item] = (HOLDS, None)
                break
            if r != z3.sat:
                self.stats["unknown"] += 1
                rest = list(left.values())
                if len(rest) == 1:
                    out[rest[0]] = (UNKNOWN, None)
                else:
                    work += [rest[:len(rest) // 2], rest[len(rest) // 2:]]
                break
            self.stats["sat"] += 1
            true = model_true(solver.model())
            name = next(n for n in left if n in true)
            item = left.pop(name)
            witness = validate(item, solver.model(), level)
            if witness is None:
                self.stats["refined"] += 1
                refine.append(item)
                if level is not True and len(refine) > max(8, len(batch) // 20):
                    refine += list(left.values())        # this level is too coarse here: move on
                    break
            else:
                out[item] = (FAILS, witness)
            solver.add(z3.Not(z3.Bool(name, self.enc.ctx)))
            if left:
                solver.add(any_of([z3.Bool(n, self.enc.ctx) for n in left], self.enc))
            self.progress(cid, len(out), total)
        self.progress(cid, len(out), total)
        return refine

    @property
    def structure(self):
        """The tree's :class:`btmc.premises.structure.Structure` (built once)."""
        if self._structure is None:
            from .premises.structure import Structure
            self._structure = Structure(self.tree, self.enc.reads, self.enc.constraint_masks)
        return self._structure

    def view(self, k: int, exact: bool) -> View:
        a = self.tree.act[k]
        key = (a, exact)
        if key not in self._views:
            self._views[key] = View(self.enc, mask_of(self.model, self.model.actions[a].writes), exact)
        return self._views[key]

    def states(self, m, written: int, view: View | None = None) -> tuple[int, int]:
        """``(s, s')`` as bit masks from a solver model (unassigned = false;
        abstracted independent subtrees take their realisable witness)."""
        true = model_true(m)
        index = self.model.index
        s = t = 0
        for name in true:
            if name.endswith("'"):
                i = index.get(name[:-1])
                if i is not None and written >> i & 1:
                    t |= 1 << i
            else:
                i = index.get(name)
                if i is not None:
                    s |= 1 << i
        t |= s & ~written
        if view is not None and not view.exact:
            s2 = view.concretize(true, s)
            t = (t & written) | (s2 & ~written)
            s = s2
        return s, t

    def step_of(self, m) -> StepKind:
        return StepKind.COMPLETE if "#complete" in model_true(m) else StepKind.CONTINUE

    # -- building blocks of the queries ---------------------------------------
    def domain(self) -> list:
        return [t for _, t in self.enc.domain()]

    def transition(self, k: int, v: View) -> list:
        """``T_k(s, s')`` with ``s'`` = ``v``'s primed side: a continue step
        (only ``changes`` move; needs duration >= 2) or a complete step
        (``post`` + ``effects`` true), and ``D(s')``."""
        enc, a = self.enc, self.tree.action(k)
        written = v.written
        forced = {self.model.index[l.cond]: l.positive for l in a.forced}
        changes = {self.model.index[c] for c in a.changes}
        cont = [enc.y[i] == enc.x[i] for i in forced if i not in changes]
        comp = [enc.y[i] if val else enc.ny[i] for i, val in forced.items()]
        terms = [z3.If(self.complete, all_of(comp, enc), all_of(cont, enc) if a.duration >= 2 else enc.false)]
        terms += [t for _, t in enc.domain(written)]
        return terms

    def step_states(self, k: int, m, exact) -> tuple[int, int, StepKind] | None:
        """``(s, s', step)`` from a model of a query about a step of node
        ``k``, when it replays: ``s`` in D selects ``k`` and ``s -> s'`` is
        that step (explicit semantics); else None."""
        v = self.view(k, exact)
        s, t = self.states(m, v.written, v)
        step = self.step_of(m)
        if self.sem.in_domain(s) and self.sem.select(s) == (RUNNING, k) and self.sem.step_ok(s, k, step, t):
            return s, t, step
        return None

    # -- reachable / dead nodes (docs/spec.md section 5) ----------------------
    def check_reachable(self) -> list[int]:
        """Reachable: ``D and sel_k`` satisfiable.  Returns the dead nodes.

        A witness is first built from the subtrees' realisable assignments
        (every left sibling on the path set to return what lets the tick go
        on) and checked on the explicit semantics.  For the nodes where that
        fails: when the state space is small enough for
        :func:`btmc.engines.tables.full_tables`, the tick is evaluated on every state of
        ``D`` (exhaustive); otherwise they go to the solver in batches (an
        unsat batch proves all its nodes dead; a model is a witness for one
        node, validated before it counts)."""
        rest = []
        constructed = self._constructed_witnesses()
        for k in self.nodes:
            if k in constructed:
                self.reachable[k] = HOLDS
                self.stats["constructed"] += 1
            else:
                rest.append(k)
        from .engines.tables import full_tables
        tables = full_tables(self.tree) if rest else None
        if tables is not None:                      # small state space: enumerate it
            import numpy as np
            dom, sel = tables
            live = set(np.unique(sel[dom]).tolist())
            for k in rest:
                self.reachable[k] = HOLDS if k in live else FAILS
            self.stats["enumerated"] += len(rest)
            return [k for k in rest if k not in live]
        self.progress("reachable", len(self.nodes) - len(rest), len(self.nodes))

        coarse = View(self.enc, 0, exact=False)    # every subtree abstracted: cheap, proves most dead nodes

        def pick(k, level):
            return coarse if level == "coarse" else self.view(k, level)

        def build(k, level):
            v = pick(k, level)
            return [v.reach(k, False)], v

        def validate(k, m, level):
            s, _ = self.states(m, 0, pick(k, level))
            return {} if self.sem.in_domain(s) and self.sem.select(s) == (RUNNING, k) else None
        decided = self.decide_batch("reachable", rest, build, validate, levels=("coarse", False, True))
        dead = []
        for k in rest:
            status, _ = decided[k]            # "fails" = a violation of deadness: reachable
            self.reachable[k] = {HOLDS: FAILS, FAILS: HOLDS, UNKNOWN: UNKNOWN}[status]
            if status == HOLDS:
                dead.append(k)
        return dead

    def _constructed_witnesses(self) -> set[int]:
        """The action nodes with a witness state built from the left siblings
        of their path: each set to a realisable assignment (of the conditions
        it reads) that makes it return what lets the tick go on.  One pass,
        parents before children; the state of a child is its left sibling's
        plus that sibling's assignment.  Where two assignments agree on every
        shared condition, each sibling still goes on in the combined state, so
        the tick reaches the node: the state is a witness once it is in ``D``."""
        tree, enc = self.tree, self.enc
        found: set[int] = set()
        stack = [(0, 0, 0, True)]                     # node, state, assigned conditions, consistent
        while stack:
            i, s, assigned, ok = stack.pop()
            kind = tree.kind[i]
            if kind == ACTION:
                if ok and self.sem.in_domain(s):
                    found.add(i)
                continue
            if kind == CONDITION:
                continue
            want_success = kind == SEQUENCE
            entries = []
            kids = tree.children(i)
            for c in kids:
                entries.append((c, s, assigned, ok))
                if not ok or c == kids[-1]:           # the last child has no right sibling to reach
                    continue
                if tree.kind[c] == ACTION:            # it runs: nothing right of it is reached
                    ok = False
                    continue
                if tree.kind[c] == CONDITION:
                    mask = 1 << tree.cond[c]
                    bits = mask if bool(tree.positive[c]) == want_success else 0
                else:
                    mask = enc.reads[c]
                    bits = next((b for (sv, fv, av), b in sorted(enc.realizable(c).items(), reverse=True)
                                 if (sv if want_success else fv)), None)
                    if bits is None:
                        ok = False
                        continue
                if (s ^ bits) & assigned & mask:      # the assignments disagree
                    ok = False
                    continue
                s, assigned = s | bits, assigned | mask
            stack.extend(reversed(entries))
        return found

    def live(self) -> list[int]:
        """Action nodes the per-node checks apply to (reachable, or not known dead)."""
        return [k for k in self.nodes if self.reachable.get(k) != FAILS]
    # -- unsat cores ------------------------------------------------------------
    def tracked_constraints(self):
        return [("constraint:%d" % j, t) for j, t in enumerate(self.enc.domain_terms)]

    def minimal_core(self, terms, track, core):
        """Deletion-based minimisation of an unsat core (small cores only)."""
        if core is None or len(core) > 40:
            return core or []
        by_name = dict(track)
        keep = list(core)
        for name in list(core):
            trial = [n for n in keep if n != name]
            r, _ = self.solve(terms + [by_name[n] for n in trial], kind="core")
            if r == "unsat":
                keep = trial
        return keep

    # -- per-node transition checks -----------------------------------------------
    def per_node(self, premise) -> CheckResult:
        """Decide a :class:`btmc.premises.base.StepPremise` on every live action
        node: ``D(s) and sel_k(s) and T_k(s,s') and premise.violation`` in
        batches; each model is replayed with ``premise.validate``."""
        res = CheckResult(premise.id)

        def build(k, exact):
            v = self.view(k, exact)
            return [v.reach(k, False)] + self.transition(k, v) + premise.violation(self, k, v), v

        def check_model(k, m, exact):
            found = self.step_states(k, m, exact)
            if found is None:
                return None
            s, t, step = found
            return premise.validate(self, k, s, t, step)
        live = self.live()
        items = [k for k in live if not premise.structural(self, k)]
        self.stats["structural"] += len(live) - len(items)
        decided = self.decide_batch(premise.id, items, build, check_model)
        for k in items:
            status, w = decided[k]
            if status == UNKNOWN:
                res.undecided.append(k)
            elif status == FAILS:
                res.failures.append(Failure(k, self.tree.action(k).id, w, premise.message(self, k, w)))
        return res.finish()


PARALLEL_MIN = 2 * BATCH              # fewer items are not worth a process pool


# ---------------------------------------------------------------------------
# helpers
# ---------------------------------------------------------------------------

_DEFINE = re.compile(r"\(define-fun \|?([^\s|]+)\|? \(\) Bool\s+true\)")


def model_true(m) -> set[str]:
    """Names of the Booleans a model makes true, in one call (parsing the
    model's text is much faster than evaluating variable by variable)."""
    cached = getattr(m, "_btmc_true", None)
    if cached is None:
        cached = set(_DEFINE.findall(m.sexpr()))
        m._btmc_true = cached
    return cached

