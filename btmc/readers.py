"""Which options read a condition, without a set per option (issue 19).

Assumption 2 (docs/spec.md section 5) pairs every option ``P`` (a non-condition
child of a Fallback: a PPA's ``Sequence(pre(a)..., a)`` on trees Algorithm 1
builds) with the action nodes that write a condition ``P`` reads; the cost
model (:mod:`btmc.engines.bdd_cost`) counts those pairs.  Listing, for every
condition, the options whose subtree reads it costs the sum of the options'
read sets: on a deep chain (``gen_models.py chain``) the option at depth ``d``
reads every condition below it, so that sum is quadratic in the tree.

Both questions are answered here from the condition *leaves* instead.  An
option reads ``c`` exactly when it is an ancestor of a leaf that reads ``c``
(a condition leaf reads its condition; a ``--prune-dead`` leaf also the
conditions of its And-Or formula), so the options reading ``c`` are the union
of the option ancestors of those leaves:

* :func:`reader_counts` -- how many options read each condition.  The leaves
  of ``c`` in preorder ``l_1 < l_2 < ...``: ``l_i`` adds its option ancestors
  that are not ancestors of ``l_{i-1}``; an ancestor of ``l_i`` is one of
  ``l_{i-1}``'s exactly when its number is at most ``l_{i-1}`` (preorder: a
  subtree is a range).  One preorder sweep with the stack of open options
  counts them with a bisection.
* :class:`Readers` -- the options reading ``c`` that end left of a node
  ``k``: from the nearest option above each leaf of ``c`` (each such option
  once), left of ``k``, the walk up the option ancestors while they end left
  of ``k``, stopping at an option already found.  The cost is the options
  returned plus the option ancestors of ``k`` that are nearest to a leaf of
  ``c`` (they start left of ``k`` but end right of it).
"""

from __future__ import annotations

from bisect import bisect_left, bisect_right

from .tree import CONDITION, FALLBACK


def options_of(tree) -> list[int]:
    """The options: the children of Fallbacks that are not conditions."""
    return [c for p in tree.nodes_of_kind(FALLBACK) for c in tree.children(p) if tree.kind[c] != CONDITION]


def _bits(mask: int):
    while mask:
        low = mask & -mask
        yield low.bit_length() - 1
        mask ^= low


def reader_counts(tree, leaf_reads, n: int) -> list[int]:
    """For each of the ``n`` conditions, the number of options whose subtree
    reads it; ``leaf_reads(i)`` is the bit mask a condition leaf ``i`` reads."""
    out = [0] * n
    last = [-1] * n                          # the previous leaf reading each condition
    stack: list[int] = []                    # the open options around the sweep (preorder numbers)
    ends: list[int] = []
    option = set(options_of(tree))
    kind, size = tree.kind, tree.size
    for i in range(len(tree)):
        while ends and ends[-1] <= i:
            stack.pop()
            ends.pop()
        if i in option:
            stack.append(i)
            ends.append(i + size[i])
        elif kind[i] == CONDITION:
            depth = len(stack)
            for c in _bits(leaf_reads(i)):
                out[c] += depth - bisect_right(stack, last[c])
                last[c] = i
    return out


class Readers:
    """The options of ``options`` whose subtree reads a condition, by where
    they end (module docstring); ``leaf_reads(i)`` as in :func:`reader_counts`."""

    def __init__(self, tree, options, leaf_reads):
        self.tree = tree
        option = set(options)
        self.up = up = [-1] * len(tree)         # the nearest option strictly above each node
        parent = tree.parent
        heads: dict[int, set[int]] = {}
        for i in range(1, len(tree)):
            p = parent[i]
            up[i] = p if p in option else up[p]
            if tree.kind[i] == CONDITION and up[i] >= 0:
                for c in _bits(leaf_reads(i)):
                    heads.setdefault(c, set()).add(up[i])
        # condition -> the nearest options above its leaves, in preorder
        self.heads = {c: sorted(hs) for c, hs in heads.items()}

    def ending_before(self, k: int, conditions: int, found: set[int]) -> None:
        """Add to ``found`` every option that reads a condition of the mask
        ``conditions`` and ends left of node ``k`` (``found`` must hold only
        such options: a walk stops at one)."""
        up, size = self.up, self.tree.size
        for c in _bits(conditions):
            heads = self.heads.get(c)
            if not heads:
                continue
            for j in range(bisect_left(heads, k) - 1, -1, -1):
                P = heads[j]
                while P >= 0 and P + size[P] <= k and P not in found:
                    found.add(P)
                    P = up[P]
