"""The tree of Algorithm 1 without building it: ticks, sizes and DFS numbers.

A tick from one state enters only the nodes it reaches, so a check that
follows runs from a start (the ``from-initial`` check, docs/spec.md section
6b) needs only those nodes, even when the whole tree has 10^10 nodes (the
IPC ferry with 10 locations).  :class:`LazyTree` is that tree, implicit:

* the subtree Algorithm 1 builds for a literal depends only on the literal
  and a small *context*: the literals of the PPAs above it that it can reach
  (the recursion guard of docs/spec.md section 2), and, with ``prune_dead``,
  the literals guaranteed on its path (:func:`btmc.backchain.build`'s dead-
  expansion pruning).  A PPA is the key ``(literal, path, guaranteed)`` of
  :mod:`btmc.treesize`, literals as bit positions and sets as bit masks;
  sizes, action nodes and sums of durations are memoised on it, exactly as
  :func:`btmc.treesize.count` counts;
* node numbers are the DFS numbers :func:`btmc.backchain.build` gives (root
  0, children left to right): a node's number is its parent's plus one plus
  the sizes of its left siblings, so the numbers, the progress order and the
  counter reset of docs/spec.md section 4 are those of the built tree
  (tests/test_lazy.py compares them on every state of small trees);
* whether a state lies in ``S0^AO`` (Definition 9) is evaluated in that
  state, on the And-Or tree's memo keys, without writing the formula (which
  is exponential in the depth);
* nothing recurses: every walk keeps its own stack.

:class:`LazySemantics` is :class:`btmc.semantics.Semantics` with the tick of
the implicit tree, so traces, validation and the explorer of
:mod:`btmc.initial` work on either kind of tree.
"""

from __future__ import annotations

from functools import lru_cache

from .backchain import FullAO, achievers
from .errors import ResourceLimit
from .formula import conj
from .model import Model
from .semantics import Semantics
from .treesize import LiteralGraph
from .vocabulary import Tick

SUCCESS, FAILURE, RUNNING = Tick
MAX_KEYS = 2_000_000      # distinct subtrees counted at most: about 20 s and 0.8 GB on this machine
MAX_WORK = 50_000_000     # children read while counting them, at most: about 30 s on this machine
_PASS, _FAIL = (SUCCESS, None, None), (FAILURE, None, None)


def settle(key, memo: dict, step):
    """``memo[key]``, computed without recursion: ``step(k)`` gives ``(value,
    None)`` once the children it reads are in ``memo``, else ``(None, child)``
    for a child to settle first.  The keys form a DAG (a PPA literal is on its
    descendants' paths, so a key never reaches itself)."""
    stack = [key]
    while stack:
        k = stack[-1]
        if k in memo:
            stack.pop()
            continue
        value, need = step(k)
        if need is not None:
            stack.append(need)
            continue
        memo[k] = value
        stack.pop()
    return memo[key]


class LazyTree:
    """The tree :func:`btmc.backchain.build` would build from ``model``, implicit.

    A child of a Sequence is an ``int`` (a literal left as a condition leaf)
    or a key tuple (a literal expanded into a PPA)."""

    def __init__(self, model: Model, prune_dead: bool = False, max_keys: int | None = None):
        self.model = model
        self.prune_dead = prune_dead
        self.max_keys = MAX_KEYS if max_keys is None else max_keys
        self.ach = achievers(model)
        self.g = LiteralGraph(model, self.ach)
        self.recursion: list = []                 # not tracked without building
        self.ao_override: dict = {}
        self._tau = [a.duration for a in model.actions]
        self._count: dict[tuple, tuple[int, int, int]] = {}    # key -> (nodes, action nodes, sum tau)
        self._actions: dict[int, int] = {}        # action node number -> action index (those met so far)
        self._goals = self.g.goal_children(model.goals, prune_dead)
        nodes, acts, tau = self._count_children(self._goals)
        self.nodes, self.action_count, self.sum_tau = 1 + nodes, acts, tau

    # -- structure --------------------------------------------------------
    def __len__(self) -> int:
        return self.nodes

    def options(self, key: tuple) -> list[tuple[int, list]]:
        """The PPA's options in order (:meth:`btmc.treesize.LiteralGraph.options`)."""
        return self.g.options(key, self.prune_dead)

    def _too_many(self, keys: int, work: int) -> str:
        what = ("more than %s distinct subtrees (btmc.lazy.MAX_KEYS)" % format(self.max_keys, ",")
                if keys >= self.max_keys else "%s distinct subtrees with more than %s children between "
                "them (btmc.lazy.MAX_WORK)" % (format(keys, ","), format(MAX_WORK, ",")))
        return ("the tree has %s: even the implicit tree cannot count them, and it needs their sizes "
                "for the node numbers and Theorem 1's bound sum tau (a smaller problem, or a domain "
                "whose achievers share more, fits)" % what)

    def size(self, child) -> int:
        return 1 if child.__class__ is int else self._count[child][0]

    # -- counting (sizes, action nodes, sum tau), post-order ------------------
    def _count_children(self, children: list) -> tuple[int, int, int]:
        count = self._count
        stack = [c for c in children if c.__class__ is tuple]
        work = 0                                         # children read, at most MAX_WORK
        while stack:
            key = stack[-1]
            if key in count:
                stack.pop()
                continue
            opts = self.options(key)
            work += sum(len(kids) for _, kids in opts)
            if len(count) >= self.max_keys or work > MAX_WORK:
                raise ResourceLimit(self._too_many(len(count), work))
            missing = [c for _, kids in opts for c in kids if c.__class__ is tuple and c not in count]
            if missing:
                stack.extend(missing)
                continue
            stack.pop()
            nodes, acts, tau = 2, 0, 0                   # the Fallback and its condition
            for a, kids in opts:
                n, k, t = self._sum(kids)
                nodes, acts, tau = nodes + 2 + n, acts + 1 + k, tau + self._tau[a] + t
            count[key] = (nodes, acts, tau)
        return self._sum(children)

    def _sum(self, children: list) -> tuple[int, int, int]:
        nodes = acts = tau = 0
        for c in children:
            if c.__class__ is int:
                nodes += 1
            else:
                n, k, t = self._count[c]
                nodes, acts, tau = nodes + n, acts + k, tau + t
        return nodes, acts, tau

    # -- the tick --------------------------------------------------------
    def tick(self, s: int) -> tuple[Tick, int | None, int | None]:
        """``(root status, running action node, its action index)`` in the
        state ``s`` (bit ``i``: condition ``i``), by Table I."""
        memo: dict[tuple, tuple] = {}
        for key in self._goals:
            if key.__class__ is tuple:
                self._tick_key(key, s, memo)
        status, rel, act = self._sequence(self._goals, s, memo, 1, None)
        if rel is not None:
            self._actions[rel] = act
        return status, rel, act

    @staticmethod
    def _holds(b: int, s: int) -> bool:
        return (s >> (b >> 1) & 1) != (b & 1)

    def _sequence(self, children, s: int, memo: dict, offset: int, action: int | None):
        """A Sequence whose children start at node ``offset``: the ``children``,
        then (an option) the action node.  Every key child is in ``memo`` or
        returned as ``(None, key, None)``: tick it first."""
        for c in children:
            if c.__class__ is int:
                out = _PASS if self._holds(c, s) else _FAIL
            else:
                out = memo.get(c)
                if out is None:
                    return None, c, None
            status, rel, act = out
            if status != SUCCESS:
                return status, None if rel is None else offset + rel, act
            offset += self.size(c)
        if action is not None:
            return RUNNING, offset, action
        return _PASS

    def _tick_key(self, key: tuple, s: int, memo: dict) -> None:
        """Tick the PPA ``key`` into ``memo``: (status, running node relative to
        the PPA's root, action index), its descendants first."""
        settle(key, memo, lambda k: self._tick_step(k, s, memo))

    def _tick_step(self, k: tuple, s: int, memo: dict):
        if self._holds(k[0], s):
            return _PASS, None                           # the PPA's condition holds
        offset = 2
        for a, kids in self.options(k):
            status, run, act = self._sequence(kids, s, memo, offset + 1, a)
            if status is None:
                return None, run                         # tick that child first
            if status != FAILURE:
                return (status, run, act), None
            offset += 2 + sum(self.size(c) for c in kids)
        return _FAIL, None

    # -- naming nodes met by ticks ---------------------------------------
    def action(self, k: int):
        return self.model.actions[self._actions[k]]

    def label(self, k: int) -> str:
        return self.action(k).label if k in self._actions else "node %d" % k

    def describe(self, k: int) -> str:
        return "%s (node %d)" % (self.label(k), k)

    # -- And-Or (Definition 9) -------------------------------------------
    def in_ao(self, s: int) -> bool:
        """Does ``s`` satisfy ``AO``?  The And-Or tree of a literal on a path
        (:class:`btmc.backchain.FullAO`, which pruning keeps exact) holds when
        the literal does or, unless it is a leaf (no achiever, or on the path),
        when all preconditions of one achiever do; evaluated per memo key
        ``(literal, path & reach)``, short-circuiting, on an explicit stack."""
        g, memo = self.g, {}
        for goal in self.model.goals:
            b = g.bit(goal)
            if not self._ao_key((b, 0), s, memo):
                return False
        return True

    def _ao_key(self, key: tuple, s: int, memo: dict) -> bool:
        return settle(key, memo, lambda k: self._ao_step(k, s, memo))

    def _ao_step(self, k: tuple, s: int, memo: dict):
        g = self.g
        b, path = k
        if self._holds(b, s) or not g.ach[b] or path >> b & 1:
            return self._holds(b, s), None
        inner = path | 1 << b
        for a in g.ach[b]:
            for p in g.pre[a]:
                child = (p, inner & g.reach[p])
                v = memo.get(child)
                if v is None:
                    return None, child                   # evaluate that child first
                if not v:
                    break
            else:
                return True, None                        # every precondition of ``a`` holds
        return False, None

    def ao_formula(self):
        """``AO`` of the whole tree as a formula (exponential in the depth; the
        tests compare it with the built tree's)."""
        full = FullAO(self.model, self.ach)
        return conj(full(g, frozenset()) for g in self.model.goals)


class LazySemantics(Semantics):
    """:class:`Semantics` over a :class:`LazyTree`: the same states and steps,
    the tick of the implicit tree."""

    def __init__(self, tree: LazyTree):
        super().__init__(tree)
        self.select = lru_cache(maxsize=1 << 16)(self._select)

    def _select(self, s: int):
        status, k, _ = self.tree.tick(s)
        return status, k

    def action_index(self, k: int) -> int:
        return self.tree._actions[k]

    def in_and_or(self, s: int) -> bool:
        return self.in_domain(s) and self.tree.in_ao(s)


LazyTree.semantics_class = LazySemantics       # what btmc.semantics.compiled builds for it
