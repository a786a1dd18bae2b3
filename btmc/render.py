"""Plain-text renderings for the terminal: the tree, Table III, the And-Or tree.

Symbols follow py_trees' ASCII display and the paper's Table I: ``[->]``
Sequence, ``[?]`` Fallback, ``( )`` Condition (an oval), ``[ ]`` Action (a box).
"""

from __future__ import annotations

from .analysis import AndOrTree, acc_table
from .tree import ACTION, CONDITION, FALLBACK, SEQUENCE, Tree

SYMBOLS = {SEQUENCE: "[->]", FALLBACK: "[?]", CONDITION: "( )", ACTION: "[ ]"}


def table(headers: list[str], rows: list[list[str]]) -> str:
    """A left-aligned text table."""
    widths = [max(len(str(x)) for x in col) for col in zip(headers, *rows)] if rows else \
        [len(h) for h in headers]
    fmt = "  ".join("%%-%ds" % w for w in widths)
    lines = [fmt % tuple(headers), "  ".join("-" * w for w in widths)]
    lines += [(fmt % tuple(str(x) for x in r)).rstrip() for r in rows]
    return "\n".join(lines)


def tree_text(tree: Tree) -> str:
    width = len(str(len(tree) - 1))
    depth = [0] * len(tree)
    lines = []
    for i in range(len(tree)):
        if i:
            depth[i] = depth[tree.parent[i]] + 1
        k = tree.kind[i]
        extra = ""
        if k == ACTION:
            extra = "  (tau %d)" % tree.action(i).duration
        elif k == CONDITION and any(r.node == i for r in tree.recursion):
            extra = "  (not expanded: achieved by an ancestor PPA)"
        lines.append("%*d  %s%s %s%s" % (width, i, "    " * depth[i], SYMBOLS[k], tree.label(i), extra))
    return "\n".join(lines)


def recursion_notes(tree: Tree) -> list[str]:
    out = []
    for r in tree.recursion:
        path = " -> ".join(tree.describe(p) for p in r.ppa_path)
        out.append("%s stays a condition: it is already being achieved on its root path (%s)"
                   % (tree.describe(r.node), path))
    return out


def acc_text(tree: Tree) -> str:
    rows = [[r["node"], r["label"], " AND ".join(r["post_labels"]), " AND ".join(r["acc_labels"]) or "-"]
            for r in acc_table(tree)]
    return table(["node", "action", "objectives (post)", "ACC (Lemma 2)"], rows)


def and_or_text(ao: AndOrTree) -> str:
    nodes = ao.nodes
    depth = [0] * len(nodes)
    lines = []
    for n in nodes:
        for c in n["children"]:
            depth[c] = depth[n["id"]] + 1
        label = n["label"] if n["kind"] == "condition" else n["kind"].upper()
        if n["kind"] == "and" and not n["children"]:
            label += " (no conditions: true)"
        lines.append("%s%s" % ("    " * depth[n["id"]], label))
    return "\n".join(lines)
