"""Backward chaining: Algorithm 1 with PPA-BTs (spec section 2, Fig. 3-5).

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
from .model import Model
from .tree import ACTION, CONDITION, FALLBACK, SEQUENCE, RecursionStop, Tree

DEFAULT_MAX_NODES = 5_000_000


def achievers(model: Model) -> dict[Lit, list[int]]:
    """Literal -> indices of the actions with it in ``post``, in file order."""
    out: dict[Lit, list[int]] = {}
    for i, a in enumerate(model.actions):
        for lit in a.post:
            if i not in out.setdefault(lit, []):
                out[lit].append(i)
    return out


def build(model: Model, max_nodes: int | None = DEFAULT_MAX_NODES) -> Tree:
    """Algorithm 1 on ``model``'s goals.

    Raises :class:`~btmc.errors.ResourceLimit` (with the size the tree would
    have and the literals that multiply it) when it would exceed ``max_nodes``.
    """
    ach = achievers(model)
    tree = Tree(model)
    root = tree.add(SEQUENCE, -1)
    # work items, popped from the end: ("lit", lit, parent, ppa_path)
    # | ("option", action index, parent, ppa_path) | ("close", node)
    work: list[tuple] = [("close", root)]
    work.extend(("lit", g, root, ()) for g in reversed(model.goals))
    while work:
        item = work.pop()
        what = item[0]
        if what == "close":
            tree.close(item[1])
            continue
        if max_nodes is not None and len(tree) >= max_nodes:
            raise ResourceLimit(_too_large(model, max_nodes))
        if what == "action":
            tree.add(ACTION, item[2], action=item[1])
        elif what == "lit":
            _, lit, parent, ppa_path = item
            achieving = [p for p in ppa_path if tree.literal(p) == lit]
            if lit not in ach or achieving:
                node = tree.add(CONDITION, parent, lit)
                if achieving:
                    cut = ppa_path.index(achieving[-1]) + 1
                    tree.recursion.append(RecursionStop(node, lit, ppa_path[:cut]))
                continue
            ppa = tree.add(FALLBACK, parent, lit)
            tree.add(CONDITION, ppa, lit)
            work.append(("close", ppa))
            work.extend(("option", a, ppa, ppa_path + (ppa,)) for a in reversed(ach[lit]))
        else:                                          # "option": Sequence(pre(a)..., a)
            _, a, parent, ppa_path = item
            seq = tree.add(SEQUENCE, parent)
            work.append(("close", seq))
            work.append(("action", a, seq))
            work.extend(("lit", p, seq, ppa_path) for p in reversed(model.actions[a].pre))
    return tree


# ---------------------------------------------------------------------------
# Size without building (for --max-nodes)
# ---------------------------------------------------------------------------

def tree_size(model: Model) -> tuple[int, Counter]:
    """The number of nodes Algorithm 1 would build, and how many times each
    literal is expanded into a PPA, computed without building the tree.

    The subtree of a literal depends only on which of the literals it can
    reach through the achiever graph are on its PPA path, so sizes are
    memoised on (literal, that intersection).
    """
    ach = achievers(model)
    reach: dict[Lit, frozenset] = {}

    def reachable(lit: Lit) -> frozenset:
        if lit in reach:
            return reach[lit]
        seen, todo = {lit}, [lit]
        while todo:
            cur = todo.pop()
            for a in ach.get(cur, ()):
                for p in model.actions[a].pre:
                    if p not in seen:
                        seen.add(p)
                        todo.append(p)
        reach[lit] = frozenset(seen)
        return reach[lit]

    memo: dict[tuple, tuple[int, Counter]] = {}

    def size(lit: Lit, on_path: frozenset) -> tuple[int, Counter]:
        key = (lit, on_path & reachable(lit))
        if key in memo:
            return memo[key]
        if lit not in ach or lit in on_path:
            result = (1, Counter())
        else:
            total, counts = 2, Counter({lit: 1})      # the Fallback and its condition
            inner = on_path | {lit}
            for a in ach[lit]:
                total += 2                            # the option's Sequence and its action
                for p in model.actions[a].pre:
                    n, c = size(p, inner)
                    total += n
                    counts.update(c)
            result = (total, counts)
        memo[key] = result
        return result

    import sys
    old = sys.getrecursionlimit()
    sys.setrecursionlimit(max(old, 20000))
    try:
        total, counts = 1, Counter()
        for g in model.goals:
            n, c = size(g, frozenset())
            total += n
            counts.update(c)
    finally:
        sys.setrecursionlimit(old)
    return total, counts


def _too_large(model: Model, max_nodes: int) -> str:
    try:
        total, counts = tree_size(model)
    except RecursionError:
        return ("backward chaining would build more than %d nodes (--max-nodes); the chain of "
                "achievers is too deep to count" % max_nodes)
    top = ", ".join("%s (%s times)" % (lit, format(n, ",")) for lit, n in counts.most_common(5))
    return ("backward chaining would build a tree of %s nodes, more than --max-nodes %s; "
            "the literals expanded most often: %s" % (format(total, ","), format(max_nodes, ","), top))
