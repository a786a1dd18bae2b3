"""The ``from-initial`` check (docs/spec.md section 6b): from the user's start.

With an ``initial`` formula, ``I = D and initial``; the check holds when from
every state of ``I`` (run counter 0) every run reaches ``S0`` within
``sum tau`` ticks.  It is decided on the (state, counter) pairs reachable
from ``I``, explored on the fly as SPIN does: a depth-first search that keeps
each pair's longest run to ``S0`` once its successors are done.  The search
ends at the first counterexample:

* the root returns Failure (absorbed in ``F0``);
* a selected action has no successor (stuck: a deadlock);
* a successor is on the search stack (a lasso: the run cycles forever);
* a start whose longest run is longer than ``sum tau`` (an overrun).

When none exists, every run from ``I`` converges and the witness is the
longest run from the start (for a PDDL problem, with no ``changes``, the only
run: a plan).  The tree may be a built :class:`btmc.tree.Tree` or an implicit
:class:`btmc.lazy.LazyTree`; either way only the pairs the runs reach are
visited, with no ``2^n`` table.  Every counterexample and every witness run
is validated on the explicit semantics (:func:`btmc.trace.validate`).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

from .errors import InternalError
from .formula import And, Const, Iff, Implies, Not, Or, Var, fold
from .results import CheckResult, Failure, RunWitness
from .semantics import bit_predicate, compiled
from .trace import Step, Trace, to_json, validate
from .vocabulary import RunKind, Status, StepKind, Tick

MAX_INITIAL_STATES = 100_000         # states of I enumerated at most (beyond: unknown)
MAX_PAIRS = 5_000_000                # (state, counter) pairs explored at most (beyond: unknown)


@dataclass
class Exploration:
    """What the search found: ``kind`` is a :class:`RunKind` (a counterexample),
    ``"converges"``, or ``"unknown"`` with a ``reason``."""

    kind: str
    path: list                       # [(state, counter, step to the next)]
    cycle_start: int | None = None
    longest: int | None = None
    pairs: int = 0
    reason: str = ""


# ---------------------------------------------------------------------------
# I = D and initial
# ---------------------------------------------------------------------------

def initial_states(model, limit: int = MAX_INITIAL_STATES) -> list[int] | None:
    """Every state of ``I`` as a bit mask, in increasing order, or None when
    there are more than ``limit``.  A complete conjunction of literals (a PDDL
    ``:init``) is one state at once; otherwise a BDD of ``I`` (CUDD) counts
    the states exactly and lists them."""
    single = _complete_state(model)
    if single is not None:
        preds = [bit_predicate(model, c.formula) for c in model.constraints]
        return [single] if all(p(single) for p in preds) else []
    from dd import cudd
    bdd = cudd.BDD()
    names = ["x%d" % i for i in range(len(model.conditions))]
    bdd.declare(*names)
    u = _bdd(model.initial, model, bdd)
    for c in model.constraints:
        u &= _bdd(c.formula, model, bdd)
    if int(bdd.count(u, nvars=len(names))) > limit:
        return None
    return sorted(sum(1 << int(k[1:]) for k, v in a.items() if v) for a in bdd.pick_iter(u, care_vars=names))


def _complete_state(model) -> int | None:
    """The state a conjunction of one literal per condition names, else None."""
    f = model.initial
    lits = f.children if isinstance(f, And) else (f,)
    s, seen = 0, set()
    for lit in lits:
        positive = isinstance(lit, Var)
        var = lit if positive else lit.children[0] if isinstance(lit, Not) else None
        if not isinstance(var, Var) or var.name in seen:
            return None
        seen.add(var.name)
        if positive:
            s |= 1 << model.index[var.name]
    return s if len(seen) == len(model.conditions) else None


def _bdd(f, model, bdd):
    def combine(node, k):
        if isinstance(node, Var):
            return bdd.var("x%d" % model.index[node.name])
        if isinstance(node, Const):
            return bdd.true if node.value else bdd.false
        if isinstance(node, Not):
            return ~k[0]
        if isinstance(node, And):
            out = bdd.true
            for x in k:
                out &= x
            return out
        if isinstance(node, Or):
            out = bdd.false
            for x in k:
                out |= x
            return out
        if isinstance(node, Implies):
            return ~k[0] | k[1]
        assert isinstance(node, Iff)
        return k[0].equiv(k[1])
    return fold(f, combine)


# ---------------------------------------------------------------------------
# the search
# ---------------------------------------------------------------------------

class _Loop:
    """The closed loop of docs/spec.md section 4 over (state, counter) pairs,
    with the tick of every state met memoised (a search meets each state
    many times: as a pair, and as the target of its predecessors' steps)."""

    def __init__(self, sem):
        self.sem = sem
        self.ticks: dict[int, tuple] = {}

    def select(self, s: int):
        out = self.ticks.get(s)
        if out is None:
            out = self.ticks[s] = self.sem.select(s)
        return out

    def successors(self, pair) -> list[tuple[tuple[int, int], str]]:
        """``[((t, counter'), step)]``: continue steps (while counter + 1 < tau;
        the counter goes on while the same node stays selected), then
        completions."""
        s, c = pair
        sem = self.sem
        k = self.select(s)[1]
        a = sem.action_of(k)
        out = []
        if c + 1 < a.duration:
            for t in sem.continue_successors(s, k):
                out.append(((t, c + 1 if self.select(t)[1] == k else 0), StepKind.CONTINUE))
        for t in sem.complete_successors(s, k):
            out.append(((t, 0), StepKind.COMPLETE))
        return out


def explore(sem, starts: list[int], bound: int, deadline: float | None = None,
            max_pairs: int = MAX_PAIRS, progress=None) -> Exploration:
    """Depth-first search of the closed loop from ``(s, 0)`` for each start."""
    loop = _Loop(sem)
    height: dict[tuple[int, int], int] = {}       # finished pairs: longest run to S0, in ticks
    best: dict[tuple[int, int], tuple] = {}       # finished pair -> (successor of its longest run, step)
    for n, s0 in enumerate(starts):
        start = (s0, 0)
        if start in height:
            continue
        found = _search(loop, start, height, best, deadline, max_pairs)
        if found is not None:
            found.pairs = len(height)
            return found
        if progress:
            progress("from-initial", n + 1, len(starts))
        if height[start] > bound:
            return Exploration(RunKind.OVERRUN, _longest(start, best), None, height[start], len(height))
    longest = max(height[(s, 0)] for s in starts)
    worst = max(starts, key=lambda s: height[(s, 0)])
    return Exploration("converges", _longest((worst, 0), best), None, longest, len(height))


def _search(loop, start, height, best, deadline, max_pairs) -> Exploration | None:
    kind, succ = _enter(loop, start, height)
    if kind is not None:
        return Exploration(kind, [(start[0], start[1], None)])
    if succ is None:                             # already in S0
        return None
    stack = [[start, None, succ, 0]]             # [pair, step that led here, successors, next index]
    on_stack = {start: 0}
    checked = 0
    while stack:
        frame = stack[-1]
        pair, _, succ, i = frame
        if i == len(succ):                       # every successor done: the pair's longest run
            stack.pop()
            del on_stack[pair]
            top = max(succ, key=lambda qs: height[qs[0]])
            height[pair] = 1 + height[top[0]]
            best[pair] = top
            continue
        frame[3] = i + 1
        q, step = succ[i]
        if q in height:
            continue
        if q in on_stack:                        # a cycle outside S0
            return Exploration(RunKind.LASSO, _stack_path(stack, step), on_stack[q])
        kind, qsucc = _enter(loop, q, height)
        if kind is not None:
            return Exploration(kind, _stack_path(stack, step) + [(q[0], q[1], None)])
        if qsucc is None:
            continue
        if len(height) + len(on_stack) >= max_pairs:
            return Exploration("unknown", [], reason="more than %d (state, counter) pairs are reachable "
                               "(btmc.initial.MAX_PAIRS); the bdd engine handles larger sets" % max_pairs)
        checked += 1
        if deadline is not None and checked % 1024 == 0 and time.monotonic() > deadline:
            return Exploration("unknown", [], reason="the time budget ran out")
        on_stack[q] = len(stack)
        stack.append([q, step, qsucc, 0])
    return None


def _enter(loop, pair, height):
    """Classify a newly met pair: ``(None, None)`` in S0 (finished, height 0),
    ``(ABSORBED, None)`` in F0, ``(STUCK, None)`` running without a
    successor, else ``(None, its successors)`` to search it."""
    status = loop.select(pair[0])[0]
    if status == Tick.SUCCESS:
        height[pair] = 0
        return None, None
    if status == Tick.FAILURE:
        return RunKind.ABSORBED, None
    succ = loop.successors(pair)
    return (RunKind.STUCK, None) if not succ else (None, succ)


def _stack_path(stack, last_step) -> list:
    """[(state, counter, step to the next)] along the search stack."""
    out = []
    for i, frame in enumerate(stack):
        step = stack[i + 1][1] if i + 1 < len(stack) else last_step
        out.append((frame[0][0], frame[0][1], step))
    return out


def _longest(pair, best) -> list:
    """The longest run from ``pair`` to S0, following each pair's best successor."""
    out = []
    while pair in best:
        nxt, step = best[pair]
        out.append((pair[0], pair[1], step))
        pair = nxt
    out.append((pair[0], pair[1], None))
    return out


# ---------------------------------------------------------------------------
# the check
# ---------------------------------------------------------------------------

def check(tree, deadline: float | None = None, progress=None, max_pairs: int = MAX_PAIRS) -> CheckResult:
    """``from-initial`` on ``tree`` (a built tree or a :class:`LazyTree`)."""
    res = CheckResult("from-initial")
    model = tree.model
    sem = compiled(tree)
    bound = tree.sum_tau
    res.bound = bound
    starts = initial_states(model)
    if starts is None:
        res.status = Status.UNKNOWN
        res.note = ("the initial formula has more than %d states; the explicit search enumerates "
                    "them one by one" % MAX_INITIAL_STATES)
        return res
    inside = sum(1 for s in starts if sem.in_and_or(s))
    res.extra["initial_states"] = len(starts)
    res.extra["in_S0_AO"] = inside == len(starts)
    found = explore(sem, starts, bound, deadline, max_pairs, progress)
    res.extra["pairs"] = found.pairs
    if found.kind == "unknown":
        res.status, res.note = Status.UNKNOWN, found.reason
        return res
    trace = _trace(tree, sem, found)
    problems = validate(trace, tree)
    if problems:
        raise InternalError("from-initial %s run does not replay: %s" % (found.kind, problems[0]))
    res.extra["run"] = completed_actions(tree, trace)
    if found.kind == "converges":
        res.status, res.longest = Status.HOLDS, found.longest
        res.extra["witness"] = to_json(trace, tree)
        return res
    res.status = Status.FAILS
    if found.kind == RunKind.LASSO:
        res.extra["cycle_start"] = sum(1 for st in trace.steps[:trace.cycle_start] if st.step == "complete")
    res.failures.append(Failure(None, None, RunWitness(trace, to_json(trace, tree)), trace.message))
    return res


def _trace(tree, sem, found: Exploration) -> Trace:
    from .engines import describe
    steps = [Step(s, c, step) for s, c, step in found.path]
    kind = "run" if found.kind == "converges" else found.kind
    bound = tree.sum_tau
    if kind == "run":
        message = "every run from the initial states reaches S0; the longest takes %d tick(s) of at most %d" \
            % (found.longest, bound)
    else:
        message = "from the initial state, " + describe(kind, steps, found.cycle_start, sem, bound)
    return Trace(kind, steps, "from-initial", found.cycle_start, message=message)


def completed_actions(tree, trace: Trace) -> list[str]:
    """The actions a run completes, in order; a PDDL model names them in PDDL
    form, ``(unstack c a)`` (its ``pddl`` info maps action ids to them)."""
    sem = compiled(tree)
    names = getattr(getattr(tree.model, "pddl", None), "action_names", None) or {}
    out = []
    for st in trace.steps:
        if st.step == StepKind.COMPLETE:
            k = sem.select(st.state)[1]
            aid = sem.action_of(k).id
            out.append(names.get(aid, aid))
    return out
