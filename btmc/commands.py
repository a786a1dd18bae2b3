"""The core sub-commands: ``tree``, ``acc``, ``andor``, ``check``, ``trace``."""

from __future__ import annotations

import argparse

from . import analysis, backchain, render
from .cli import EXIT_OK, dump_json, write_output
from .model import load


def add_model_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("model", metavar="MODEL", help="model file (YAML, docs/model-format.md)")
    p.add_argument("--max-nodes", type=int, default=backchain.DEFAULT_MAX_NODES, metavar="N",
                   help="stop when backward chaining would build more than N nodes "
                        "(default %(default)s)")


def load_tree(args):
    model = load(args.model)
    return model, backchain.build(model, max_nodes=args.max_nodes)


def register(sub) -> None:
    p = sub.add_parser("tree", help="the backward chained tree (Algorithm 1) with DFS numbers")
    add_model_arguments(p)
    p.add_argument("--format", choices=("text", "json", "dot"), default="text")
    p.add_argument("--json", action="store_const", const="json", dest="format",
                   help="same as --format json")
    p.add_argument("--flatten", action="store_true",
                   help="the flattened form of Section IV-D (Fig. 9)")
    p.set_defaults(func=cmd_tree)

    p = sub.add_parser("acc", help="Table III: objectives and ACC (Lemma 2) of every action node")
    add_model_arguments(p)
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_acc)

    p = sub.add_parser("andor", help="the And-Or tree (Definition 9) and its formula")
    add_model_arguments(p)
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_andor)


def cmd_tree(args) -> int:
    model, tree = load_tree(args)
    if args.flatten:
        return _flat(args, tree)
    if args.format == "json":
        out = dump_json(tree.to_json())
    elif args.format == "dot":
        from .export.dot import to_dot
        out = to_dot(tree)
    else:
        notes = render.recursion_notes(tree)
        out = render.tree_text(tree) + "\n" + "".join("note: %s\n" % n for n in notes)
    write_output(None, out)
    return EXIT_OK


def _flat(args, tree) -> int:
    rows = analysis.flatten(tree)
    if args.format == "json":
        out = dump_json({"rows": [{"node": r.node, "action": tree.action(r.node).id,
                                   "success": [str(x) for x in r.success],
                                   "failure": [str(x) for x in r.failure]} for r in rows]})
    else:
        lines = ["Fallback"]
        for r in rows:
            conds = [tree.model.label(x) for x in r.success] + \
                    ["not (%s)" % tree.model.label(x) for x in r.failure]
            lines.append("    Sequence(%s -> %s)" % (", ".join(conds) or "true", tree.describe(r.node)))
        out = "\n".join(lines) + "\n"
    write_output(None, out)
    return EXIT_OK


def cmd_acc(args) -> int:
    model, tree = load_tree(args)
    if args.json:
        rows = [{k: r[k] for k in ("node", "action", "label", "post", "acc")} for r in analysis.acc_table(tree)]
        out = dump_json({"actions": rows})
    else:
        out = render.acc_text(tree) + "\n"
    write_output(None, out)
    return EXIT_OK


def cmd_andor(args) -> int:
    model, tree = load_tree(args)
    ao = analysis.and_or(tree)
    if args.json:
        out = dump_json(ao.to_json())
    else:
        out = render.and_or_text(ao) + "\n\nAO = " + ao.to_json()["formula"] + "\n"
    write_output(None, out)
    return EXIT_OK
