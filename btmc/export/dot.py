"""Graphviz DOT text of a tree, drawn as in the paper (Table I): Sequence
``->`` and Fallback ``?`` as boxes with the symbol, conditions as ovals,
actions as boxes.  ``status`` (node -> success|failure|running) colours a
witness state as in Fig. 6: green Success, red Failure, yellow Running.
``acc`` (node -> [label]) lists the ACC under each action."""

from __future__ import annotations

from ..tree import ACTION, CONDITION, FALLBACK, SEQUENCE, Tree

COLOURS = {"success": "#7fd17f", "failure": "#f08080", "running": "#ffe066"}


def _quote(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'


def to_dot(tree: Tree, status: dict[int, str] | None = None, acc: dict[int, list[str]] | None = None,
           name: str | None = None) -> str:
    status = status or {}
    lines = ["digraph %s {" % _quote(name or tree.model.name),
             '  graph [rankdir=TB, ordering=out, nodesep=0.25, ranksep=0.4];',
             '  node [fontname="Helvetica", fontsize=11];']
    for i in range(len(tree)):
        k = tree.kind[i]
        attrs = {}
        if k == SEQUENCE:
            attrs.update(label="&rarr;", shape="box", width="0.4", height="0.3")
        elif k == FALLBACK:
            attrs.update(label="?", shape="box", width="0.4", height="0.3")
        elif k == CONDITION:
            attrs.update(label=tree.label(i), shape="ellipse")
        else:
            text = tree.label(i)
            if acc and acc.get(i):
                text += "\nACC: " + ", ".join(acc[i])
            attrs.update(label=text, shape="box")
        attrs["tooltip"] = "node %d" % i
        if i in status:
            attrs.update(style="filled", fillcolor=COLOURS[status[i]])
        body = ", ".join("%s=%s" % (key, _quote(value)) for key, value in attrs.items())
        lines.append("  n%d [%s];" % (i, body))
    for i in range(1, len(tree)):
        lines.append("  n%d -> n%d;" % (tree.parent[i], i))
    lines.append("}")
    return "\n".join(lines) + "\n"
