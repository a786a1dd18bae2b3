"""Backward chaining: Algorithm 1 with PPA-BTs (docs/spec.md section 2, Fig. 3-5).

The tree starts as ``Sequence(g1, ..., gM)``.  A condition literal ``l`` whose
parent is a Sequence and that is in ``post(a)`` of some action is replaced by
its PPA-BT ``Fallback(l, Sequence(pre(a1)..., a1), Sequence(pre(a2)..., a2), ...)``
with the achievers in file order; expansion repeats on the precondition
leaves.  Only ``post`` literals make an achiever (``effects`` never do).  A
literal already achieved by an ancestor PPA on the same root path stays a
condition leaf (that expansion would never end) and is recorded in
``tree.recursion``.

The construction is iterative (an explicit work stack), so chains thousands of
levels deep build without recursion, and it emits nodes in preorder, which is
the DFS numbering of Theorem 1's proof.
"""

from __future__ import annotations

from collections import Counter

from .errors import ResourceLimit
from .formula import Lit
from .implication import add, implications
from .model import Model
from .tree import ACTION, CONDITION, FALLBACK, SEQUENCE, RecursionStop, Tree

DEFAULT_MAX_NODES = 1_000_000
# with an initial key, past this size the region-wide checks (minutes on such a
# tree) give way to from-initial on the implicit tree (btmc.lazy), which needs no build
REGION_MAX_NODES = 200_000


def achievers(model: Model) -> dict[Lit, list[int]]:
    """Literal -> indices of the actions with it in ``post``, in file order."""
    out: dict[Lit, list[int]] = {}
    for i, a in enumerate(model.actions):
        for lit in a.post:
            if i not in out.setdefault(lit, []):
                out[lit].append(i)
    return out


def build(model: Model, max_nodes: int | None = DEFAULT_MAX_NODES, prune_dead: bool = False) -> Tree:
    """Algorithm 1 on ``model``'s goals.

    ``prune_dead`` (optional, docs/design.md "Pruning dead expansions") also
    leaves a literal as a condition leaf where the tick can never enter its
    PPA's options, so every node below would be dead:

    * the literal is *guaranteed* on its root path: a left sibling in an
      ancestor Sequence requires it (that sibling must succeed first), or an
      ancestor PPA requires its negation (the PPA's condition must fail);
    * an earlier precondition of the same option can never succeed there
      (its negation is guaranteed), so the tick never gets past it.

    What is guaranteed also includes what D implies: the constraints that are
    one literal, and the two-literal clauses as implications
    (:mod:`btmc.implication`; ``!(p & q)``: ``p`` guaranteed makes ``!q``
    guaranteed).  The pruned tree ticks exactly like the full one in every
    state of D (same selected action, same DFS order of the surviving nodes;
    without constraints, in every state) and only dead action nodes disappear.  A pruned leaf keeps, for the And-Or tree, the
    AO formula of the expansion it replaces (``tree.ao_override``, built once
    per literal and context by :class:`FullAO`), so ``AO`` and every check
    that reads it are those of the full tree.  ``tree.pruned`` counts the cuts.

    Raises :class:`~btmc.errors.ResourceLimit` (with the size the tree would
    have and the literals that multiply it) when it would exceed ``max_nodes``;
    the size is counted first (:mod:`btmc.treesize`), so a refusal costs no
    building; the count is skipped when :func:`size_bound` already shows the
    tree fits.
    """
    ach = achievers(model)
    bound = None if max_nodes is None else size_bound(model, ach, max_nodes)
    if max_nodes is not None and (bound is None or bound > max_nodes):
        from .treesize import count
        size = count(model, ach, prune_dead)
        if size.nodes > max_nodes:
            raise ResourceLimit(_too_large(model, max_nodes, prune_dead, size))
    tree = Tree(model)
    tree.pruned = 0
    tree.prune_dead = prune_dead
    full_ao = FullAO(model, ach) if prune_dead else None
    start, implied = implications(model) if prune_dead else (frozenset(), None)
    root = tree.add(SEQUENCE, -1)
    # Work items are popped in preorder, so when an item with parent p is
    # popped the open nodes are exactly the root path of p: the PPAs on it are
    # ``ppa_stack`` (kept in step by "close"), and ``open_ppas[lit]`` says
    # where the ones achieving ``lit`` sit on it -- no per-item copy of the path, so
    # a chain N levels deep costs O(N), not O(N^2).
    # Items: ("lit", lit, parent, guaranteed, blocked) | ("option", a, parent, guaranteed)
    # | ("action", a, parent) | ("close", node)
    ppa_stack: list[int] = []
    open_ppas: dict[Lit, list[int]] = {}
    work: list[tuple] = [("close", root)]
    work.extend(reversed(_sequence_items(model.goals, root, start, implied)))
    while work:
        item = work.pop()
        what = item[0]
        if what == "close":
            node = item[1]
            tree.close(node)
            if ppa_stack and ppa_stack[-1] == node:
                ppa_stack.pop()
                open_ppas[tree.literal(node)].pop()
            continue
        if max_nodes is not None and len(tree) >= max_nodes:
            raise ResourceLimit(_too_large(model, max_nodes, prune_dead))
        if what == "action":
            tree.add(ACTION, item[2], action=item[1])
        elif what == "lit":
            _, lit, parent, guaranteed, blocked = item
            achieving = open_ppas.get(lit)
            cut = prune_dead and (blocked or lit in guaranteed)
            if lit not in ach or achieving or cut:
                node = tree.add(CONDITION, parent, lit)
                if achieving:
                    at = achieving[-1] + 1             # the deepest open PPA achieving lit
                    tree.recursion.append(RecursionStop(node, lit, tuple(ppa_stack[:at])))
                elif cut:
                    tree.pruned += 1
                    tree.ao_override[node] = full_ao(lit, frozenset(tree.literal(p) for p in ppa_stack))
                continue
            ppa = tree.add(FALLBACK, parent, lit)
            tree.add(CONDITION, ppa, lit)
            open_ppas.setdefault(lit, []).append(len(ppa_stack))     # its position on the stack
            ppa_stack.append(ppa)
            work.append(("close", ppa))
            inner = add(guaranteed, lit.negated(), implied) if prune_dead else guaranteed
            work.extend(("option", a, ppa, inner) for a in reversed(ach[lit]))
        else:                                          # "option": Sequence(pre(a)..., a)
            _, a, parent, guaranteed = item
            seq = tree.add(SEQUENCE, parent)
            work.append(("close", seq))
            work.append(("action", a, seq))
            work.extend(reversed(_sequence_items(model.actions[a].pre, seq, guaranteed, implied)))
    return tree


class FullAO:
    """``AO`` of the subtree Algorithm 1 builds for a literal (Definition 9),
    without building it: ``l or AND(AO(pre)...) or ...`` over the achievers,
    a literal on the PPA path (``on_path``) or without achievers being just
    itself.  Memoised on (literal, the literals of ``on_path`` it can reach),
    as :func:`tree_size` is, so the formulas form a small DAG."""

    def __init__(self, model: Model, ach):
        self.model, self.ach = model, ach
        self.memo: dict[tuple, object] = {}
        self._reach: dict = {}

    def reachable(self, lit: Lit) -> frozenset:
        if lit not in self._reach:
            seen, todo = {lit}, [lit]
            while todo:
                for a in self.ach.get(todo.pop(), ()):
                    for p in self.model.actions[a].pre:
                        if p not in seen:
                            seen.add(p)
                            todo.append(p)
            self._reach[lit] = frozenset(seen)
        return self._reach[lit]

    def __call__(self, lit: Lit, on_path: frozenset):
        from .formula import conj, disj
        work = [(lit, on_path, False)]
        while work:
            cur, path, ready = work.pop()
            key = (cur, path & self.reachable(cur))
            if key in self.memo:
                continue
            if cur not in self.ach or cur in path:
                self.memo[key] = cur.formula()
                continue
            inner = path | {cur}
            kids = [(p, inner) for a in self.ach[cur] for p in self.model.actions[a].pre]
            if ready:
                options = []
                for a in self.ach[cur]:
                    options.append(conj(self.memo[(p, inner & self.reachable(p))]
                                        for p in self.model.actions[a].pre))
                self.memo[key] = disj([cur.formula()] + options)
            else:
                work.append((cur, path, True))
                work.extend((p, q, False) for p, q in kids if (p, q & self.reachable(p)) not in self.memo)
        return self.memo[(lit, on_path & self.reachable(lit))]


def _sequence_items(lits, parent, guaranteed, implied):
    """Work items for the literal children of a Sequence, left to right: each
    child may rely on its left siblings having succeeded (and on what D says
    then: ``implied``, None when not pruning)."""
    items, blocked = [], False
    for lit in lits:
        items.append(("lit", lit, parent, guaranteed, blocked))
        if implied is not None:
            blocked = blocked or lit.negated() in guaranteed
            guaranteed = add(guaranteed, lit, implied)
    return items


# ---------------------------------------------------------------------------
# Size without building (for --max-nodes): btmc/treesize.py
# ---------------------------------------------------------------------------

def tree_size(model: Model, prune_dead: bool = False) -> tuple[int, Counter]:
    """The number of nodes Algorithm 1 would build (with ``prune_dead`` as in
    :func:`build`), and how many times each literal is expanded into a PPA,
    computed exactly without building the tree (:func:`btmc.treesize.count`)."""
    from .treesize import count
    c = count(model, achievers(model), prune_dead, budget=None, expansions=True)
    return c.nodes, c.expansions


def _too_large(model: Model, max_nodes: int, prune_dead: bool = False, known=None) -> str:
    """The refusal message: the size (or a lower bound), the literals expanded
    most often, and the options that change the count."""
    from .treesize import count
    c = known or count(model, achievers(model), prune_dead)
    if c.exact and not c.expansions:
        c = count(model, achievers(model), prune_dead, expansions=True)
    size = ("a tree of %s nodes" % format(c.nodes, ",") if c.exact else
            "a tree of more than %s nodes (a lower bound: the count stopped after %s distinct "
            "subtrees)" % (format(c.nodes, ","), format(c.subtrees, ",")))
    top = ", ".join("%s (%s times)" % (lit, format(n, ",")) for lit, n in c.expansions.most_common(5))
    hints = ["--max-nodes raises the bound"]
    if not prune_dead:                           # named only when it is shown to shrink the tree
        pruned = count(model, achievers(model), True)
        if pruned.exact and pruned.nodes < c.nodes:
            hints.insert(0, "--prune-dead leaves out the expansions the tick can never enter (%s nodes)"
                         % format(pruned.nodes, ","))
    info = getattr(model, "pddl", None)
    if info is not None and info.options is not None and info.options.naive:
        hints.insert(0, "without --naive-grounding, PDDL is grounded as a planner does")
    hint = "; ".join(hints)
    return ("backward chaining would build %s, more than --max-nodes %s%s (%s)"
            % (size, format(max_nodes, ","), "; the literals expanded most often: " + top if top
               else "", hint))


def size_bound(model: Model, ach, cap: int) -> int | None:
    """An upper bound on the nodes :func:`build` makes, in time linear in the
    action library, or None when the achiever graph has a cycle (a literal
    whose expansion needs itself: then the path decides where expansion
    stops, which :mod:`btmc.treesize` follows).  Without a cycle no literal
    is on its own root path, so the tree is the full expansion: a literal
    without achievers is a leaf, one with achievers
    ``Fallback(l, Sequence(pre(a)..., a), ...)``; pruning only removes
    nodes.  Values saturate at ``cap + 1`` (the bound only has to say
    whether the tree exceeds ``cap``; exact sizes can be astronomical)."""
    top = cap + 1
    size: dict[Lit, int] = {}
    open_: set[Lit] = set()
    total = 1                                    # the root Sequence
    for goal in model.goals:
        work = [(goal, False)]
        while work:
            lit, ready = work.pop()
            if lit in size:
                continue
            if lit not in ach:
                size[lit] = 1
                continue
            pres = [p for a in ach[lit] for p in model.actions[a].pre]
            if not ready:
                if lit in open_:
                    return None                  # a cycle
                open_.add(lit)
                work.append((lit, True))
                for p in pres:
                    if p in open_:
                        return None
                    if p not in size:
                        work.append((p, False))
                continue
            open_.discard(lit)
            size[lit] = min(top, 2 + 2 * len(ach[lit]) + sum(size[p] for p in pres))
        total = min(top, total + size[goal])
    return total
