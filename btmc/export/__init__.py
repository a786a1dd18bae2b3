"""Exports of a checked tree to the tools robotics users run (docs/export.md).

* :mod:`.btcpp` -- BehaviorTree.CPP v4 XML (and back);
* :mod:`.pytrees` -- py_trees 2.x trees and a stand-alone module (optional extra);
* :mod:`.dot` -- Graphviz DOT text;
* :mod:`.picture` -- SVG / PNG without Graphviz (matplotlib), or via ``dot``;
* :mod:`.witness` -- per-node tick statuses of a state (the colours of Fig. 6);
* :mod:`.commands` -- ``btmc export``.

Heavy imports (matplotlib, py_trees) happen inside the functions that need them.
"""
