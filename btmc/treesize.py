"""The size of the tree Algorithm 1 builds, counted without building it
(behind ``--max-nodes``; docs/design.md "Tree size").

The subtree Algorithm 1 grows for a literal ``l`` depends on three things of
its root path (btmc.backchain.build): the literals of the PPAs above it (a
literal already achieved there stays a leaf: the recursion guard), and, with
``prune_dead``, the literals *guaranteed* there and whether an earlier
precondition of its option is already impossible.  Only the part of those sets
that the subtree can look at matters: the literals reachable from ``l``
through achievers' preconditions (and, for the guaranteed set, their
negations).  So the counts are memoised on ``(l, path & reach(l),
guaranteed & rel(l))``, sets being bit masks over literal indices, and computed
by an explicit post-order walk (no recursion).

The number of distinct keys can grow exponentially (counting the nodes of an
unfolding is counting simple paths), so :func:`count` takes a budget of keys.
Past it, the walk stops and the result is a lower bound (``exact = False``):
every finished subtree with its exact size, every unfinished one at least its
own nodes and its finished children, every child not reached yet one node.
That is enough to refuse a tree larger than ``--max-nodes`` without waiting.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field

from .formula import Lit
from .model import Model

DEFAULT_BUDGET = 100_000         # distinct subtrees: about 1-2 s and 50 MB on this machine


@dataclass
class Count:
    """``nodes``: the tree's node count (a lower bound unless ``exact``);
    ``expansions``: literal -> number of its PPAs (exact counts only, when
    asked for); ``subtrees``: distinct memoised subtrees."""

    nodes: int
    exact: bool
    subtrees: int
    expansions: Counter = field(default_factory=Counter)


class LiteralGraph:
    """Literals as bit positions (``2*condition + (0 if positive else 1)``),
    achievers, preconditions and the reachability masks."""

    def __init__(self, model: Model, ach: dict):
        self.model = model
        self.index = model.index
        n = 2 * len(model.conditions)
        self.ach = [()] * n
        for lit, acts in ach.items():
            self.ach[self.bit(lit)] = tuple(acts)
        self.pre = [tuple(self.bit(p) for p in a.pre) for a in model.actions]
        self.reach = self._reach_masks(n)
        even = int("01" * len(model.conditions) or "0", 2) if n else 0
        self.rel = [m | ((m & even) << 1) | ((m & (even << 1)) >> 1) for m in self.reach]

        self.names = list(model.conditions)
        self.units, self.imp = 0, [0] * n           # D's literal and two-literal clauses, as masks
        from .implication import implications
        units, implied = implications(model)
        for lit in units:
            self.units |= 1 << self.bit(lit)
        for lit, more in implied.items():
            for m in more:
                self.imp[self.bit(lit)] |= 1 << self.bit(m)

    def _reach_masks(self, n: int) -> list[int]:
        """For each literal, the mask of itself and every literal its achievers'
        preconditions lead to: one OR per edge of the condensation of that
        graph, children first (a literal-by-literal search is quadratic on a
        deep chain, whose literals each reach all those below)."""
        import networkx as nx
        g = nx.DiGraph()
        g.add_nodes_from(range(n))
        g.add_edges_from((i, p) for i in range(n) for a in self.ach[i] for p in self.pre[a])
        dag = nx.condensation(g)
        masks: dict[int, int] = {}
        for c in reversed(list(nx.topological_sort(dag))):
            m = 0
            for i in dag.nodes[c]["members"]:
                m |= 1 << i
            for d in dag.successors(c):
                m |= masks[d]
            masks[c] = m
        where = dag.graph["mapping"]
        return [masks[where[i]] for i in range(n)]

    def bit(self, lit: Lit) -> int:
        return 2 * self.index[lit.cond] + (0 if lit.positive else 1)

    def goal_children(self, goals, prune_dead: bool) -> list:
        """The root Sequence's children in order: a goal left as a leaf is its
        bit, an expanded one its key ``(bit, 0, guaranteed & rel)``."""
        out, guard, blocked = [], self.units if prune_dead else 0, False
        for b in (self.bit(goal) for goal in goals):
            leaf = not self.ach[b] or (prune_dead and (blocked or guard >> b & 1))
            out.append(b if leaf else (b, 0, guard & self.rel[b] if prune_dead else 0))
            if prune_dead:
                blocked = blocked or bool(guard >> (b ^ 1) & 1)
                guard |= 1 << b | self.imp[b]
        return out

    def options(self, key: tuple, prune_dead: bool) -> list[tuple[int, list]]:
        """The options of the PPA ``key`` in order: (action index, its
        precondition children, each a leaf's bit or a PPA's key).  A
        precondition is a leaf when nothing achieves it or it is a PPA literal
        above; with ``prune_dead`` also when it is guaranteed there or follows
        an impossible one (btmc.backchain.build).  A guaranteed set holds what
        it implies in D (``imp``), so adding a literal adds its implications;
        masked to ``rel``, it stays exact for the subtree."""
        b, path, guard = key
        inner = path | 1 << b
        inner_guard = guard | 1 << (b ^ 1) | self.imp[b ^ 1] if prune_dead else 0
        out = []
        for a in self.ach[b]:
            gd, blocked, kids = inner_guard, False, []
            for p in self.pre[a]:
                if not self.ach[p] or inner >> p & 1 or (prune_dead and (blocked or gd >> p & 1)):
                    kids.append(p)
                else:
                    kids.append((p, inner & self.reach[p], gd & self.rel[p] if prune_dead else 0))
                if prune_dead:
                    blocked = blocked or bool(gd >> (p ^ 1) & 1)
                    gd |= 1 << p | self.imp[p]
            out.append((a, kids))
        return out

    def lit(self, i: int) -> Lit:
        return Lit(self.names[i // 2], i % 2 == 0)


def count(model: Model, ach: dict, prune_dead: bool = False, budget: int | None = DEFAULT_BUDGET,
          expansions: bool = False) -> Count:
    """The number of nodes :func:`btmc.backchain.build` would create (module
    docstring); ``ach`` is :func:`btmc.backchain.achievers` of ``model``."""
    g = LiteralGraph(model, ach)
    kids_of = _children(g, prune_dead)
    goals = g.goal_children(model.goals, prune_dead)
    top = [c for c in goals if c.__class__ is tuple]
    top_base = 1 + len(goals) - len(top)                  # the root Sequence and its leaf goals
    memo: dict[tuple, int] = {}
    order: list[tuple] = []
    stack: list = [(k, None) for k in reversed(top)]
    finished = True
    while stack:
        key, frame = stack.pop()
        if key in memo:
            continue
        if frame is None:
            if budget is not None and len(memo) >= budget:
                stack.append((key, None))
                finished = False
                break
            frame = kids_of(key)
            stack.append((key, frame))
            stack.extend((k, None) for k in frame[1] if k not in memo)
            continue
        total = frame[0]
        for k in frame[1]:
            total += memo[k]
        memo[key] = total
        order.append(key)
    if not finished:
        return Count(_lower_bound(memo, stack, top_base, top), False, len(memo))
    result = Count(top_base + sum(memo[k] for k in top), True, len(memo))
    if expansions:
        result.expansions = _expansions(g, order, top, kids_of)
    return result


def _children(g: LiteralGraph, prune_dead: bool):
    """``key -> (nodes of the PPA itself and of its leaf children, child keys)``."""
    def kids(key):
        opts = g.options(key, prune_dead)
        keys = [c for _, cs in opts for c in cs if c.__class__ is tuple]
        leaves = sum(len(cs) for _, cs in opts) - len(keys)
        return 2 + 2 * len(opts) + leaves, keys
    return kids


def _lower_bound(memo: dict, stack: list, top_base: int, top: list) -> int:
    """A lower bound on the total when the walk stopped early (module docstring):
    the open subtrees on the stack, deepest first, each counted with its own
    nodes, its finished children and one node per other child."""
    partial: dict[tuple, int] = {}
    for key, frame in reversed(stack):
        if frame is None or key in memo or key in partial:
            continue
        partial[key] = frame[0] + sum(memo.get(k, partial.get(k, 1)) for k in frame[1])
    return top_base + sum(memo.get(k, partial.get(k, 1)) for k in top)


def _expansions(g: LiteralGraph, order: list, top: list, kids_of) -> Counter:
    """Literal -> how many PPAs of it the tree has: occurrences of each key,
    pushed from the root down the memo DAG (reverse post-order is topological)."""
    occ: Counter = Counter(top)
    out: Counter = Counter()
    for key in reversed(order):
        n = occ.pop(key, 0)
        if not n:
            continue
        out[g.lit(key[0])] += n
        for k in kids_of(key)[1]:
            occ[k] += n
    return out
