"""The package's import graph: no circle, and no import from a lower layer to
a higher one (docs/design.md, "Layers").  Every import counts, including the
ones inside functions (a lazy import is still a dependency)."""

from __future__ import annotations

import ast
import os

import networkx as nx

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# (layer, module prefixes), lowest first; a module belongs to its longest matching prefix
LAYERS = [
    ("foundation", ["btmc.version", "btmc.vocabulary", "btmc.errors", "btmc.formula", "btmc.formula_parse",
                    "btmc.output", "btmc.progress", "btmc.casestudy", "btmc.inputs", "btmc.interrupt", "btmc.suggest",
                    "btmc.checkinfo", "btmc.terminal", "btmc.pool", "btmc.argtypes", "btmc.memory", "btmc.filenames",
                    "btmc.traceset"]),
    ("model", ["btmc.model", "btmc.writer"]),
    ("tree", ["btmc.tree", "btmc.backchain", "btmc.deviations", "btmc.implication", "btmc.treesize",
              "btmc.readers"]),
    ("semantics", ["btmc.analysis", "btmc.semantics", "btmc.reference", "btmc.trace", "btmc.results",
                   "btmc.lazy"]),
    ("encoding", ["btmc.encode", "btmc.views"]),
    ("checks", ["btmc.queries", "btmc.query_jobs", "btmc.premises", "btmc.engines", "btmc.flatten", "btmc.initial"]),
    ("run", ["btmc.verdict", "btmc.repair"]),
    ("outside", ["btmc.render", "btmc.export", "btmc.sim", "btmc.pddl", "btmc.report", "btmc.batch",
                 "btmc.repair_tree"]),
    ("cli", ["btmc.cli", "btmc.commands", "btmc.__main__", "btmc.export.commands", "btmc.sim.commands",
             "btmc.pddl.commands", "btmc.report.commands", "btmc.batch_commands",
             "btmc.repair_commands"]),
    ("api", ["btmc"]),
]


def modules() -> dict[str, str]:
    out = {}
    for d, _, files in os.walk(os.path.join(ROOT, "btmc")):
        for f in files:
            if f.endswith(".py"):
                path = os.path.join(d, f)
                name = os.path.relpath(path, ROOT)[:-3].replace(os.sep, ".")
                out[name[:-9] if name.endswith(".__init__") else name] = path
    return out


def import_graph() -> nx.DiGraph:
    mods = modules()
    graph = nx.DiGraph()
    for name, path in mods.items():
        graph.add_node(name)
        package = name if path.endswith("__init__.py") else name.rsplit(".", 1)[0]
        with open(path, encoding="utf-8") as fh:
            tree = ast.parse(fh.read())
        for node in ast.walk(tree):
            targets = []
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    parts = package.split(".")
                    parts = parts[:len(parts) - node.level + 1]
                    base = ".".join(parts + ([node.module] if node.module else []))
                for a in node.names:                # `from X import sub` imports the module X.sub
                    targets.append(base + "." + a.name if base + "." + a.name in mods else base)
            graph.add_edges_from((name, t) for t in targets if t in mods and t != name)
    return graph


def layer(name: str) -> int:
    best, level = -1, None
    for i, (_, prefixes) in enumerate(LAYERS):
        for p in prefixes:
            if (name == p or name.startswith(p + ".")) and len(p) > best:
                best, level = len(p), i
    assert level is not None, "module %s has no layer in tests/test_architecture.py" % name
    return level


def test_the_import_graph_has_no_circle():
    cycles = list(nx.simple_cycles(import_graph()))
    assert not cycles, "import circles: " + "; ".join(" -> ".join(c) for c in cycles)


def test_no_module_imports_from_a_higher_layer():
    bad = [(a, b) for a, b in import_graph().edges if layer(b) > layer(a)]
    assert not bad, "\n".join("%s (%s) imports %s (%s)" % (a, LAYERS[layer(a)][0], b, LAYERS[layer(b)][0])
                              for a, b in bad)


def test_every_module_has_a_layer():
    for name in modules():
        layer(name)
