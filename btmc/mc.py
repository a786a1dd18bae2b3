"""Closed-loop model checking: the ``convergence`` check (spec section 6) and
the region of attraction.

Two engines decide the same property -- from every state in ``D and AO``
(run counter 0) every run reaches ``S0`` within ``sum tau`` ticks (Theorem 1's
bound) -- and the tests make them agree:

* :func:`explicit` enumerates the states (numpy tables of ``D``, the tick's
  selection and ``AO`` over all ``2^n`` assignments), builds the graph over
  (state, run counter) pairs, and peels it from ``S0`` backwards: a pair is
  *good* when it is in ``S0`` or has successors that are all good; the round
  at which it becomes good is the length of its longest run.  Good pairs with
  counter 0 are the region of attraction.  Counterexamples come from a
  breadth-first search from the initial pairs, shortest first.
* :func:`symbolic` unrolls the closed loop in Z3 (bounded model checking up
  to ``sum tau`` ticks, with lasso, stuck and F0 checks at every depth); an
  unsatisfiable final query proves convergence within the bound.

Every counterexample is a :class:`btmc.trace.Trace` validated on the explicit
semantics before it is returned.
"""

from __future__ import annotations

import time
from collections import deque
from dataclasses import dataclass, field

import numpy as np
import z3

from .encode import Encoding
from .errors import InternalError
from .formula import And, Const, Iff, Implies, Not, Or, Var, fold
from .semantics import Semantics, subsets, lits_mask
from .trace import Step, Trace, validate
from .tree import ACTION, CONDITION, RUNNING, SEQUENCE, Tree

HOLDS, FAILS, UNKNOWN = "holds", "fails", "unknown"
EXPLICIT_MAX_CONDITIONS = 22
EXPLICIT_MAX_PAIRS = 60_000_000
EXPLICIT_MAX_DURATION = 10_000         # longer counter chains make the peeling take one round per tick
S0_CODE, F0_CODE = -1, -2
MAX_UNROLL = 5000                      # ticks the symbolic engine unrolls at most


@dataclass
class Convergence:
    status: str
    engine: str
    bound: int
    counterexamples: list[Trace] = field(default_factory=list)
    regions: dict | None = None
    roa_examples: list[list[str]] = field(default_factory=list)
    longest: int | None = None
    note: str = ""
    seconds: float = 0.0


# ---------------------------------------------------------------------------
# numpy tables
# ---------------------------------------------------------------------------

def formula_table(model, f, states: np.ndarray, chunk: int = 1 << 16, memo: dict | None = None) -> np.ndarray:
    """``f`` evaluated on every state of ``states`` (int64 bit masks), a chunk
    of states at a time (the fold keeps one array per sub-formula; ``memo``
    shares them between calls on the same chunk)."""
    if states.size > chunk:
        return np.concatenate([formula_table(model, f, states[lo:lo + chunk], chunk)
                               for lo in range(0, states.size, chunk)])
    idx = model.index

    def combine(node, k):
        if isinstance(node, Var):
            return ((states >> idx[node.name]) & 1).astype(bool)
        if isinstance(node, Const):
            return np.full(states.shape, node.value, dtype=bool)
        if isinstance(node, Not):
            return ~k[0]
        if isinstance(node, And):
            return np.logical_and.reduce(k)
        if isinstance(node, Or):
            return np.logical_or.reduce(k)
        if isinstance(node, Implies):
            return ~k[0] | k[1]
        assert isinstance(node, Iff)
        return k[0] == k[1]
    return fold(f, combine, memo)


def ao_table(tree: Tree, states: np.ndarray) -> np.ndarray:
    """``AO`` (Definition 9) on every state, bottom-up over the distinct
    subtree shapes (:meth:`Tree.shapes`), a chunk of states at a time."""
    out = np.empty(states.shape, dtype=bool)
    chunk = 1 << 16
    for lo in range(0, states.size, chunk):
        out[lo:lo + chunk] = _ao_chunk(tree, states[lo:lo + chunk])
    return out


def _ao_chunk(tree: Tree, states: np.ndarray) -> np.ndarray:
    shapes = tree.shapes()
    memo: dict[int, np.ndarray] = {}
    shared: dict = {}                           # sub-formulas of the pruned leaves' AO, once
    for i in _shape_order(tree):
        k = tree.kind[i]
        if k == CONDITION:
            if i in tree.ao_override:
                memo[shapes[i]] = formula_table(tree.model, tree.ao_override[i], states, memo=shared)
            else:
                memo[shapes[i]] = ((states >> tree.cond[i]) & 1).astype(bool) == bool(tree.positive[i])
        elif k != ACTION:
            kids = [memo[shapes[c]] for c in tree.children(i) if tree.kind[c] != ACTION]
            if k == SEQUENCE:
                memo[shapes[i]] = np.logical_and.reduce(kids) if kids else np.ones(states.shape, dtype=bool)
            else:
                memo[shapes[i]] = np.logical_or.reduce(kids) if kids else np.zeros(states.shape, dtype=bool)
    return memo[shapes[0]]


def _shape_order(tree: Tree) -> list[int]:
    """One node per distinct shape, children's shapes before their parents'."""
    shapes = tree.shapes()
    seen, order = set(), []
    for i in range(len(tree) - 1, -1, -1):
        if shapes[i] not in seen:
            seen.add(shapes[i])
            order.append(i)
    return order


EXPLICIT_TABLE_WORK = 600_000_000      # 2^n x subtree shapes up to which the tables are built


def full_tables(tree: Tree) -> tuple[np.ndarray, np.ndarray] | None:
    """``(D, selection)`` over all ``2^n`` states, memoised on the tree, or
    None when that is too much work (:data:`EXPLICIT_TABLE_WORK`)."""
    cached = getattr(tree, "_btmc_tables", None)
    if cached is not None:
        return cached
    n = len(tree.model.conditions)
    if n > EXPLICIT_MAX_CONDITIONS or (1 << n) * len(set(tree.shapes())) > EXPLICIT_TABLE_WORK:
        return None
    states = np.arange(1 << n, dtype=np.int64)
    dom = np.ones(states.shape, dtype=bool)
    for c in tree.model.constraints:
        dom &= formula_table(tree.model, c.formula, states)
    tree._btmc_tables = (dom, select_table(tree, states))
    return tree._btmc_tables


def select_table(tree: Tree, states: np.ndarray) -> np.ndarray:
    """The tick on every state: the selected action node, or -1 (S0) / -2 (F0)."""
    out = np.empty(states.shape, dtype=np.int32)
    chunk = 1 << 16
    for lo in range(0, states.size, chunk):
        out[lo:lo + chunk] = _select_chunk(tree, states[lo:lo + chunk])
    return out


def _select_chunk(tree: Tree, states: np.ndarray) -> np.ndarray:
    """Status of every distinct subtree shape on ``states``, with the running
    action as an offset from the subtree's root (equal subtrees number their
    nodes alike)."""
    SUCC, FAIL, RUN = 0, 1, 2
    shapes = tree.shapes()
    memo: dict[int, tuple[np.ndarray, np.ndarray | None]] = {}
    for i in _shape_order(tree):
        k = tree.kind[i]
        if k == CONDITION:
            v = ((states >> tree.cond[i]) & 1).astype(bool) == bool(tree.positive[i])
            memo[shapes[i]] = (np.where(v, SUCC, FAIL).astype(np.int8), None)
        elif k == ACTION:
            memo[shapes[i]] = (np.full(states.shape, RUN, dtype=np.int8), np.zeros(states.shape, dtype=np.int32))
        else:
            go_on = SUCC if k == SEQUENCE else FAIL
            status = np.full(states.shape, go_on, dtype=np.int8)
            run = np.full(states.shape, -1, dtype=np.int32)
            open_ = np.ones(states.shape, dtype=bool)
            for c in tree.children(i):
                cs, cr = memo[shapes[c]]
                decide = open_ & (cs != go_on)
                status[decide] = cs[decide]
                if cr is not None:
                    run[decide] = cr[decide] + (c - i)
                open_ &= ~decide
            memo[shapes[i]] = (status, run)
    status, run = memo[shapes[0]]
    return np.where(status == RUN, run, np.where(status == SUCC, S0_CODE, F0_CODE)).astype(np.int32)


# ---------------------------------------------------------------------------
# explicit engine
# ---------------------------------------------------------------------------

class PairGraph:
    """The closed loop over (state, counter) pairs of all states in D.

    Pair ids: ``offset[s] + counter``; a state selecting action node k has
    ``duration(k)`` pairs, an S0 or F0 state one.  Edges carry their step
    (0 continue, 1 complete)."""

    def __init__(self, tree: Tree):
        self.tree = tree
        model = tree.model
        self.n = n = len(model.conditions)
        states = np.arange(1 << n, dtype=np.int64)
        tables = full_tables(tree)
        if tables is None:
            tables = (np.ones(states.shape, dtype=bool), select_table(tree, states))
            for c in model.constraints:
                tables[0][:] &= formula_table(model, c.formula, states)
        self.dom, self.sel = tables
        self.ao = ao_table(tree, states) & self.dom
        self.s0 = (self.sel == S0_CODE) & self.dom
        tau = np.ones(len(tree), dtype=np.int64)
        for k in tree.action_nodes:
            tau[k] = tree.action(k).duration
        width = np.where(self.sel >= 0, tau[np.maximum(self.sel, 0)], 1) * self.dom
        self.width = width
        self.offset = np.cumsum(width) - width
        self.pairs = int(width.sum())
        self.pair_state = np.repeat(states, width)
        self.pair_counter = (np.arange(self.pairs, dtype=np.int64) - np.repeat(self.offset, width))
        self._edges(tree, states)

    def _edges(self, tree, states):
        model = tree.model
        src, dst, kind = [], [], []
        dom_states = states[self.dom]
        sel_d = self.sel[self.dom]
        for k in tree.action_nodes:
            sk = dom_states[sel_d == k]
            if sk.size == 0:
                continue
            a = tree.action(k)
            changes = sum(1 << model.index[c] for c in a.changes)
            fmask, fbits = lits_mask(model, a.forced)
            free = changes & ~fmask
            base = (sk & ~(fmask | free)) | fbits
            for v in subsets(free):                               # complete
                t = base | v
                ok = self.dom[t]
                s_ok, t_ok = sk[ok], t[ok]
                for c in range(a.duration):
                    src.append(self.offset[s_ok] + c)
                    dst.append(self.offset[t_ok])
                    kind.append(np.ones(s_ok.size, dtype=np.int8))
            if a.duration >= 2:                                   # continue
                for v in subsets(changes):
                    t = (sk & ~changes) | v
                    ok = self.dom[t]
                    s_ok, t_ok = sk[ok], t[ok]
                    same = self.sel[t_ok] == k
                    for c in range(a.duration - 1):
                        src.append(self.offset[s_ok] + c)
                        dst.append(self.offset[t_ok] + np.where(same, c + 1, 0))
                        kind.append(np.zeros(s_ok.size, dtype=np.int8))
        cat = (lambda xs, dt: np.concatenate(xs).astype(dt) if xs else np.zeros(0, dtype=dt))
        src, dst, kind = cat(src, np.int64), cat(dst, np.int64), cat(kind, np.int8)
        order = np.argsort(src, kind="stable")
        self.src, self.dst, self.kind = src[order], dst[order], kind[order]
        self.indptr = np.concatenate([[0], np.cumsum(np.bincount(self.src, minlength=self.pairs))])
        rorder = np.argsort(self.dst, kind="stable")
        self.rsrc, self.rdst = self.src[rorder], self.dst[rorder]
        self.rindptr = np.concatenate([[0], np.cumsum(np.bincount(self.rdst, minlength=self.pairs))])
        self.outdeg = np.diff(self.indptr)

    def successors(self, ids: np.ndarray):
        """(edge indices) of all out-edges of ``ids``."""
        return _ranges(self.indptr[ids], self.indptr[ids + 1])

    def predecessors(self, ids: np.ndarray):
        return self.rsrc[_ranges(self.rindptr[ids], self.rindptr[ids + 1])]

    def good(self) -> tuple[np.ndarray, np.ndarray]:
        """Pairs from which every run reaches S0, and the longest run (ticks)."""
        good = np.zeros(self.pairs, dtype=bool)
        height = np.full(self.pairs, -1, dtype=np.int64)
        frontier = self.offset[np.nonzero(self.s0)[0]]
        good[frontier] = True
        height[frontier] = 0
        left = self.outdeg.copy()
        r = 0
        while frontier.size:
            preds = self.predecessors(frontier)
            np.subtract.at(left, preds, 1)
            cand = np.unique(preds)
            new = cand[(left[cand] == 0) & ~good[cand]]
            r += 1
            good[new] = True
            height[new] = r
            frontier = new
        return good, height

    def state_of(self, pair: int) -> int:
        return int(self.pair_state[pair])


def _ranges(starts: np.ndarray, ends: np.ndarray) -> np.ndarray:
    """Concatenation of ``range(starts[i], ends[i])``, vectorised."""
    lens = ends - starts
    total = int(lens.sum())
    if total == 0:
        return np.zeros(0, dtype=np.int64)
    base = np.repeat(starts - np.concatenate([[0], np.cumsum(lens)[:-1]]), lens)
    return base + np.arange(total, dtype=np.int64)


def explicit_pairs_estimate(tree: Tree) -> int:
    return (1 << len(tree.model.conditions)) * max([tree.action(k).duration for k in tree.action_nodes] or [1])


def explicit(tree: Tree, roa_examples: int = 5) -> Convergence:
    """The explicit engine (module docstring)."""
    t0 = time.monotonic()
    g = PairGraph(tree)
    bound = tree.sum_tau
    good, height = g.good()
    init_states = np.nonzero(g.ao)[0]
    init = g.offset[init_states]
    good_state = np.zeros(g.dom.shape, dtype=bool)
    good_state[g.dom] = good[g.offset[g.dom]]
    roa = np.nonzero(good_state)[0]
    regions = {"D": int(g.dom.sum()), "S0": int(g.s0.sum()), "S0_AO": int(init_states.size),
               "roa": int(roa.size), "S0_AO_in_roa": bool(np.all(good[init]))}
    sem = Semantics(tree)
    outside = np.setdiff1d(roa, init_states)
    examples = [sem.true_conditions(int(s)) for s in outside[:roa_examples]]
    longest = int(height[init].max()) if init.size and np.all(good[init]) else None
    res = Convergence(HOLDS, "explicit", bound, regions=regions, roa_examples=examples, longest=longest)
    if not (np.all(good[init]) and (longest or 0) <= bound):
        res.status = FAILS
        res.counterexamples = _explicit_counterexamples(g, init, good, height, bound, sem)
    res.seconds = time.monotonic() - t0
    return res


def _explicit_counterexamples(g: PairGraph, init, good, height, bound, sem) -> list[Trace]:
    """Shortest counterexample of each kind, shortest overall first."""
    depth, parent, pedge = _bfs(g, init)
    reached = np.nonzero(depth >= 0)[0]
    st = g.pair_state[reached]
    sel = g.sel[st]
    found = []
    absorbed = reached[sel == F0_CODE]
    if absorbed.size:
        v = int(absorbed[np.argmin(depth[absorbed])])
        found.append(_trace(g, sem, _path(v, parent, pedge), "absorbed", None, bound))
    stuck = reached[(sel >= 0) & (g.outdeg[reached] == 0)]
    if stuck.size:
        v = int(stuck[np.argmin(depth[stuck])])
        found.append(_trace(g, sem, _path(v, parent, pedge), "stuck", None, bound))
    lasso = _lasso(g, reached, depth, parent, pedge)
    if lasso is not None:
        path, start = lasso
        found.append(_trace(g, sem, path, "lasso", start, bound))
    if not found:                                   # only an overrun is left
        v = int(init[np.argmax(np.where(good[init], height[init], -1))])
        found.append(_trace(g, sem, _longest_path(g, v, height), "overrun", None, bound))
    priority = {"lasso": 0, "absorbed": 1, "stuck": 2, "overrun": 3}
    found.sort(key=lambda t: (len(t.steps), priority[t.kind]))
    for tr in found:
        problems = validate(tr, g.tree)
        if problems:
            raise InternalError("explicit engine counterexample does not replay: %s" % problems[0])
    return found


def _bfs(g: PairGraph, init: np.ndarray):
    depth = np.full(g.pairs, -1, dtype=np.int64)
    parent = np.full(g.pairs, -1, dtype=np.int64)
    pedge = np.full(g.pairs, -1, dtype=np.int64)
    frontier = np.unique(init)
    depth[frontier] = 0
    d = 0
    while frontier.size:
        edges = g.successors(frontier)
        if edges.size == 0:
            break
        dst = g.dst[edges]
        new_mask = depth[dst] < 0
        edges, dst = edges[new_mask], dst[new_mask]
        dst_u, first = np.unique(dst, return_index=True)
        d += 1
        depth[dst_u] = d
        parent[dst_u] = g.src[edges[first]]
        pedge[dst_u] = edges[first]
        frontier = dst_u
    return depth, parent, pedge


def _path(v: int, parent, pedge) -> list[tuple[int, int]]:
    """[(pair, edge into it)] from an initial pair to ``v``."""
    out = []
    while v >= 0:
        out.append((v, int(pedge[v])))
        v = int(parent[v])
    return out[::-1]


def _lasso(g: PairGraph, reached, depth, parent, pedge):
    """A reachable cycle outside S0 with the shortest prefix, and its start."""
    import networkx as nx
    alive = np.zeros(g.pairs, dtype=bool)
    alive[reached] = True
    alive &= g.outdeg > 0
    # peel pairs without successors in the set, then without predecessors
    for _ in range(2):
        changed = True
        while changed:
            ids = np.nonzero(alive)[0]
            e = g.successors(ids)
            has_succ = np.zeros(g.pairs, dtype=bool)
            keep = alive[g.dst[e]]
            has_succ[g.src[e][keep]] = True
            e2 = _ranges(g.rindptr[ids], g.rindptr[ids + 1])
            has_pred = np.zeros(g.pairs, dtype=bool)
            keep2 = alive[g.rsrc[e2]]
            has_pred[g.rdst[e2][keep2]] = True
            new_alive = alive & has_succ & has_pred
            changed = bool((new_alive != alive).any())
            alive = new_alive
    ids = np.nonzero(alive)[0]
    if ids.size == 0:
        return None
    e = g.successors(ids)
    keep = alive[g.dst[e]]
    G = nx.DiGraph()
    G.add_edges_from(zip(g.src[e][keep].tolist(), g.dst[e][keep].tolist()))
    on_cycle = set()
    for comp in nx.strongly_connected_components(G):
        if len(comp) > 1 or any(G.has_edge(v, v) for v in comp):
            on_cycle |= comp
    if not on_cycle:
        return None
    v = min(on_cycle, key=lambda x: (depth[x], x))
    # shortest cycle through v
    prev = {v: None}
    queue = deque([v])
    back = None
    while queue and back is None:
        u = queue.popleft()
        for w in sorted(G.successors(u)):
            if w == v:
                back = u
                break
            if w not in prev:
                prev[w] = u
                queue.append(w)
    cycle = [back]
    while cycle[-1] != v:
        cycle.append(prev[cycle[-1]])
    cycle = cycle[::-1]                   # v ... back
    prefix = _path(v, parent, pedge)
    path = prefix + [(w, _edge(g, a, w)) for a, w in zip(cycle, cycle[1:])]
    return path, len(prefix) - 1


def _edge(g: PairGraph, a: int, b: int) -> int:
    edges = np.arange(g.indptr[a], g.indptr[a + 1])
    hit = edges[g.dst[edges] == b]
    return int(hit[np.argmax(g.kind[hit])]) if hit.size else -1


def _longest_path(g: PairGraph, v: int, height) -> list[tuple[int, int]]:
    out = [(v, -1)]
    while height[v] > 0:
        edges = np.arange(g.indptr[v], g.indptr[v + 1])
        e = int(edges[np.argmax(height[g.dst[edges]])])
        v = int(g.dst[e])
        out.append((v, e))
    return out


def _trace(g: PairGraph, sem: Semantics, path, kind, cycle_start, bound) -> Trace:
    steps = []
    for i, (pair, _) in enumerate(path):
        nxt_edge = path[i + 1][1] if i + 1 < len(path) else None
        if kind == "lasso" and i + 1 == len(path):
            nxt_edge = _edge(g, pair, path[cycle_start][0])
        step = None if nxt_edge is None else ("complete" if g.kind[nxt_edge] == 1 else "continue")
        steps.append(Step(g.state_of(pair), int(g.pair_counter[pair]), step))
    return Trace(kind, steps, "convergence", cycle_start, message=describe(kind, steps, cycle_start, sem, bound))


def describe(kind, steps, cycle_start, sem, bound) -> str:
    tree = sem.tree
    if kind == "lasso":
        nodes = []
        for st in steps[cycle_start:]:
            k = sem.select(st.state)[1]
            if k is not None and k not in nodes:
                nodes.append(k)
        return ("a lasso (chattering): after %d tick(s) the run cycles through %s forever without "
                "reaching the goals" % (cycle_start, ", ".join(tree.describe(k) for k in nodes)))
    if kind == "absorbed":
        return "after %d tick(s) the root returns Failure (F0) and the run stays there" % (len(steps) - 1)
    if kind == "stuck":
        k = sem.select(steps[-1].state)[1]
        return ("after %d tick(s) %s is selected in a state where no completion satisfies the constraints "
                "(a deadlock)" % (len(steps) - 1, tree.describe(k)))
    return ("the run reaches the goals only after %d ticks, more than Theorem 1's bound sum tau = %d"
            % (len(steps) - 1, bound))


# ---------------------------------------------------------------------------
# guided search (counterexamples only)
# ---------------------------------------------------------------------------

def guided(tree: Tree, seeds: list[int], max_pairs: int = 200_000) -> Convergence:
    """Depth-first search of the closed loop from ``seeds`` (states in ``D and
    AO``, e.g. the witnesses of failed premises) for a lasso, an F0 state, a
    stuck state or a run longer than the bound.  It finds counterexamples in
    models far too large to enumerate, but proves nothing: ``holds`` is never
    its answer (``unknown`` when it finds nothing)."""
    t0 = time.monotonic()
    sem = Semantics(tree)
    bound = tree.sum_tau
    res = Convergence(UNKNOWN, "guided", bound)
    seen: set[tuple[int, int]] = set()
    for seed in seeds:
        if not sem.in_domain(seed):
            continue
        found = _dfs(sem, seed, bound, seen, max_pairs)
        if found is not None:
            path, kind, start = found
            tr = Trace(kind, [Step(s, c, step) for s, c, step in path], "convergence", start,
                       message=describe(kind, [Step(s, c, step) for s, c, step in path], start, sem, bound))
            problems = validate(tr, tree)
            if problems:
                raise InternalError("guided search counterexample does not replay: %s" % problems[0])
            res.status, res.counterexamples = FAILS, [tr]
            break
        if len(seen) >= max_pairs:
            res.note = "search limit of %d (state, counter) pairs reached" % max_pairs
            break
    res.seconds = time.monotonic() - t0
    return res


def _dfs(sem: Semantics, seed: int, bound: int, seen: set, max_pairs: int):
    """Iterative DFS from (seed, 0); returns (path, kind, cycle_start) or None.
    ``path`` lists (state, counter, step to the next)."""
    start = (seed, 0)
    if start in seen:
        return None
    stack = [(start, iter(sem.successors(*start)))]
    on_stack = {start: 0}
    steps: list[str | None] = []
    seen.add(start)
    while stack:
        (s, c), it = stack[-1]
        status = sem.select(s)[0]
        path = lambda: [(p[0][0], p[0][1], steps[i] if i < len(steps) else None)  # noqa: E731
                        for i, p in enumerate(stack)]
        if status == "failure":
            return path(), "absorbed", None
        if status == RUNNING and not sem.successors(s, c):
            return path(), "stuck", None
        if len(stack) > bound + 1 and status != "success":
            return path()[:bound + 2], "overrun", None
        nxt = next(it, None)
        if nxt is None:
            stack.pop()
            del on_stack[(s, c)]
            if steps:
                steps.pop()
            continue
        t, c2, step = nxt
        key = (t, c2)
        if key in on_stack:
            steps.append(step)
            p = path()
            return p, "lasso", on_stack[key]
        if key in seen or len(seen) >= max_pairs:
            continue
        seen.add(key)
        steps.append(step)
        on_stack[key] = len(stack)
        stack.append((key, iter(sem.successors(t, c2))))
    return None


# ---------------------------------------------------------------------------
# symbolic engine (bounded model checking)
# ---------------------------------------------------------------------------

def symbolic(tree: Tree, timeout: float | None = None, deadline: float | None = None,
             progress=None) -> Convergence:
    """Bounded model checking over ``sum tau`` ticks (module docstring)."""
    t0 = time.monotonic()
    bound = tree.sum_tau
    res = Convergence(UNKNOWN, "symbolic", bound)
    if bound > MAX_UNROLL:
        res.note = ("Theorem 1's bound is %d ticks; the symbolic engine unrolls at most %d" % (bound, MAX_UNROLL))
        return res
    bmc = _BMC(tree)
    try:
        outcome = bmc.run(bound, timeout, deadline, progress)
    finally:
        res.seconds = time.monotonic() - t0
    if outcome is None:
        res.note = "a solver call returned unknown (timeout or budget)"
        return res
    if outcome == "holds":
        res.status = HOLDS
        res.note = "no run of %d ticks from D and AO avoids S0" % bound
        return res
    res.status = FAILS
    problems = validate(outcome, tree)
    if problems:
        raise InternalError("symbolic engine counterexample does not replay: %s" % problems[0])
    res.counterexamples = [outcome]
    return res


class _BMC:
    """The unrolled closed loop: state ``x_t`` (one Bool per condition) and run
    counter ``c_t`` (a bit-vector) per tick.  S0, F0 and stuck states stutter,
    so a run that is not in S0 at tick ``sum tau`` is a counterexample."""

    def __init__(self, tree: Tree):
        self.tree, self.model = tree, tree.model
        self.enc = enc = Encoding(tree)
        self.sem = Semantics(tree)
        self.nodes = tree.action_nodes
        taus = [tree.action(k).duration for k in self.nodes] or [1]
        self.width = max(2, int(max(taus)).bit_length() + 1)
        self.xs, self.cs, self.cmp = [], [], []
        self.solver = z3.SolverFor("QF_FD")
        self.base = {("sel", k): enc.reach(k) for k in self.nodes}
        self.base["s0"], self.base["f0"] = enc.status(0)
        self.base["ao"] = enc.ao(0)
        self.base["d"] = z3.And([t for _, t in enc.domain()]) if self.model.constraints else enc.true
        for k, term in self._stuck_formulas().items():
            self.base[("nocomp", k)] = term
        self._at: dict = {}
        idx = self.model.index
        self.changes = {k: {idx[c] for c in tree.action(k).changes} for k in self.nodes}
        self.forced = {k: {idx[l.cond]: l.positive for l in tree.action(k).forced} for k in self.nodes}

    def _stuck_formulas(self):
        """For each node: no completion from s satisfies D (over x)."""
        enc, model = self.enc, self.model
        out = {}
        for k in self.nodes:
            a = self.tree.action(k)
            forced = {model.index[l.cond]: l.positive for l in a.forced}
            free = [model.index[c] for c in a.changes if model.index[c] not in forced]
            blocked = []
            for values in _assignments(len(free)):
                fixed = dict(forced)
                fixed.update(zip(free, values))
                parts = [t for _, t in enc.domain(0, fixed)]
                blocked.append(z3.Not(z3.And(parts)) if parts else enc.false)
            out[k] = z3.And(blocked) if blocked else enc.false
        return out

    def at(self, key, t):
        """The base term ``key`` over the state of tick ``t`` (memoised)."""
        if (key, t) not in self._at:
            self._at[(key, t)] = z3.substitute(self.base[key], list(zip(self.enc.x, self.xs[t])))
        return self._at[(key, t)]

    def new_step(self):
        t = len(self.xs)
        self.xs.append([z3.Bool("%s@%d" % (c, t)) for c in self.model.conditions])
        self.cs.append(z3.BitVec("counter@%d" % t, self.width))
        self.cmp.append(z3.Bool("complete@%d" % t))
        return t

    def stuck(self, t):
        if ("stuck", t) not in self._at:
            parts = [z3.And(self.at(("sel", k), t), z3.UGE(self.cs[t] + 1, self.tree.action(k).duration),
                            self.at(("nocomp", k), t)) for k in self.nodes]
            self._at[("stuck", t)] = z3.Or(parts) if parts else z3.BoolVal(False)
        return self._at[("stuck", t)]

    def absorbing(self, t):
        return z3.Or(self.at("s0", t), self.at("f0", t), self.stuck(t))

    def transition(self, t):
        """Tick t -> t+1 (spec section 4), one constraint per condition for
        the frame rule."""
        x, y, c, c2, cmp = self.xs[t], self.xs[t + 1], self.cs[t], self.cs[t + 1], self.cmp[t]
        sel = {k: self.at(("sel", k), t) for k in self.nodes}
        writers_any = [[] for _ in x]
        writers_cmp = [[] for _ in x]
        parts = []
        for k in self.nodes:
            tau = self.tree.action(k).duration
            for i in self.changes[k]:
                writers_any[i].append(sel[k])
            for i, val in self.forced[k].items():
                if i not in self.changes[k]:
                    writers_cmp[i].append(sel[k])
            forced = [y[i] if val else z3.Not(y[i]) for i, val in self.forced[k].items()]
            parts.append(z3.Implies(z3.And(sel[k], cmp), z3.And(forced)))
            if tau >= 2:
                parts.append(z3.Implies(z3.And(sel[k], z3.Not(cmp)), z3.ULT(c + 1, tau)))
            else:
                parts.append(z3.Implies(sel[k], cmp))
        for i in range(len(x)):
            may = writers_any[i] + ([z3.And(cmp, z3.Or(writers_cmp[i]))] if writers_cmp[i] else [])
            parts.append(z3.Or([y[i] == x[i]] + may) if may else y[i] == x[i])
        same = z3.Or([z3.And(sel[k], self.at(("sel", k), t + 1)) for k in self.nodes]) \
            if self.nodes else z3.BoolVal(False)
        parts.append(c2 == z3.If(z3.Or(cmp, z3.Not(same)), z3.BitVecVal(0, self.width), c + 1))
        parts.append(self.at("d", t + 1))
        stutter = z3.And([a == b for a, b in zip(x, y)] + [c == c2])
        return z3.If(self.absorbing(t), stutter, z3.And(parts))

    def run(self, bound, timeout, deadline, progress, early_depth=40):
        """Deepen with early lasso / F0 / stuck checks up to ``early_depth``,
        then ask once whether a run of ``bound`` ticks avoids S0."""
        s = self.solver
        self.new_step()
        s.add(self.at("d", 0), self.at("ao", 0), self.cs[0] == 0)
        for d in range(0, bound + 1):
            if deadline is not None and time.monotonic() > deadline:
                return None
            if d > 0:
                self.new_step()
                s.add(self.transition(d - 1))
            goals = []
            if d <= early_depth:
                if d > 0:
                    same = [z3.And([a == b for a, b in zip(self.xs[i], self.xs[d])] + [self.cs[i] == self.cs[d]])
                            for i in range(d)]
                    goals.append(("lasso", z3.And(z3.Not(self.absorbing(d)), z3.Or(same))))
                goals += [("absorbed", self.at("f0", d)), ("stuck", self.stuck(d))]
            if d == bound:
                goals.append(("overrun", z3.Not(self.at("s0", d))))
            for kind, goal in goals:
                r = self._check(s, goal, timeout, deadline)
                if r is None:
                    return None
                if r is not False:
                    return self._trace(r, d, kind)
            if progress:
                progress("convergence (symbolic)", d, bound)
        return "holds"

    def _check(self, s, goal, timeout, deadline):
        ms = []
        if timeout is not None:
            ms.append(timeout)
        if deadline is not None:
            ms.append(deadline - time.monotonic())
        if ms:
            left = min(ms)
            if left <= 0:
                return None
            s.set("timeout", max(1, int(left * 1000)))
        s.push()
        s.add(goal)
        r = s.check()
        m = s.model() if r == z3.sat else None
        s.pop()
        if r == z3.unsat:
            return False
        if r == z3.sat:
            return m
        return None

    def _trace(self, m, d, kind) -> Trace:
        states, counters = [], []
        for t in range(d + 1):
            st = 0
            for i, v in enumerate(self.xs[t]):
                if z3.is_true(m.eval(v, model_completion=True)):
                    st |= 1 << i
            states.append(st)
            counters.append(m.eval(self.cs[t], model_completion=True).as_long())
        if kind == "overrun":
            kind, states, counters, cycle_start = _classify(self.sem, states, counters)
        else:
            cycle_start = None
        if kind == "lasso" and cycle_start is None:
            cycle_start = next(i for i in range(d) if states[i] == states[d] and counters[i] == counters[d])
            states, counters = states[:d], counters[:d]
        steps = []
        for i in range(len(states)):
            if i + 1 < len(states):
                nxt = (states[i + 1], counters[i + 1])
            elif kind == "lasso":
                nxt = (states[cycle_start], counters[cycle_start])
            else:
                nxt = None
            steps.append(Step(states[i], counters[i], None if nxt is None else _step_kind(self.sem, states[i], nxt)))
        return Trace(kind, steps, "convergence", cycle_start,
                     message=describe(kind, steps, cycle_start, self.sem, self.tree.sum_tau))


def _classify(sem, states, counters):
    """A run of bound+1 ticks outside S0: a lasso if a (state, counter) pair
    repeats (cut at the first repeat), absorbed / stuck if it ends there."""
    seen = {}
    for i, key in enumerate(zip(states, counters)):
        if key in seen:
            j = seen[key]
            if sem.select(key[0])[0] == RUNNING:
                return "lasso", states[:i], counters[:i], j
            return ("absorbed" if sem.select(key[0])[0] != RUNNING else "stuck"), states[:j + 1], counters[:j + 1], None
        seen[key] = i
    return "overrun", states, counters, None


def _step_kind(sem, s, nxt):
    t, c2 = nxt
    status, k = sem.select(s)
    if status != RUNNING:
        return None
    if c2 == 0 and sem.step_ok(s, k, "complete", t):
        return "complete"
    return "continue"


def _assignments(n):
    from itertools import product
    return product((False, True), repeat=n)
