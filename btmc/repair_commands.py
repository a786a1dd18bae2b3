"""``btmc repair`` and ``btmc explain`` (docs/repair.md): the command lines
and their output; the search is :mod:`btmc.repair`."""

from __future__ import annotations

from . import backchain
from .argtypes import positive_int, seconds
from .commands import add_model_arguments, load_tree
from .errors import EXIT_OK, EXIT_UNKNOWN, EXIT_VIOLATED, UsageError
from .model import load
from .output import dump_json, write_output



def register(sub) -> None:
    p = sub.add_parser("repair", help="search precondition and achiever orders for a conflict-free "
                                      "design (Section V)")
    p.add_argument("model", metavar="MODEL", nargs="?", help="model file (YAML), or a BehaviorTree.CPP "
                   "XML file btmc exported")
    p.add_argument("--tree", metavar="FILE.xml", help="repair this BehaviorTree.CPP XML tree (reorder "
                   "or copy its elements) instead of the model file")
    p.add_argument("-o", "--output", metavar="FIXED", help="write the repaired model file (or XML) here")
    p.add_argument("--reorder-only", action="store_true",
                   help="only reorder; never add a precondition literal")
    p.add_argument("--max-checks", type=positive_int, default=60, metavar="N",
                   help="candidate models to check before giving up with unknown (default %(default)s)")
    p.add_argument("--max-edits", type=positive_int, default=3, metavar="N",
                   help="edits per candidate at most (default %(default)s)")
    p.add_argument("--timeout", type=seconds, metavar="S", help="bound each solver call")
    p.add_argument("--max-nodes", type=positive_int, default=backchain.DEFAULT_MAX_NODES, metavar="N")
    p.add_argument("--json", action="store_true")
    from .batch_commands import add_pool_arguments
    add_pool_arguments(p, "check the candidate designs on N Dask worker processes, the same edits "
                          "chosen (default 1: in this process, without Dask)")
    p.set_defaults(func=cmd_repair)

    p = sub.add_parser("explain", help="one action node: its path, preconditions, ACC and where each "
                                       "ACC condition comes from (Lemma 2), and its checks")
    add_model_arguments(p)
    p.add_argument("node", metavar="NODE", help="DFS number of an action node (btmc tree), or an action id")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_explain)


def cmd_repair(args) -> int:
    from . import repair
    from .export.btcpp_read import tree_file
    xml = tree_file(args)
    if xml is not None:
        from .repair_tree import command
        return command(args, xml)
    if args.model is None:
        raise UsageError("btmc repair: give a MODEL file, or --tree FILE.xml")
    model = load(args.model)
    from .pool import maybe_pool
    with maybe_pool(args.jobs, args.scheduler) as pool:
        out = repair.search(model, max_checks=args.max_checks, max_edits=args.max_edits,
                            add_pre=not args.reorder_only, max_nodes=args.max_nodes, timeout=args.timeout,
                            pool=pool)
    with open(args.model, encoding="utf-8") as fh:
        original = fh.read()
    data = {"model": model.name, "status": out.status, "checked": out.checked,
            "before": out.remaining, "blockers": out.blockers, "edits": [], "diff": None}
    lines = []
    if out.status == "nothing":
        lines.append("%s: every premise of Theorem 1 already holds; nothing to repair." % args.model)
    elif out.status == "repaired":
        text = repair.rewrite(args.model, model, out.edits)
        fixed, (tree, checks) = repair.recheck(text, args.output or args.model, args.max_nodes)
        if not repair.holds(checks):
            from .errors import InternalError
            raise InternalError("the repaired model file does not verify when read back")
        data["edits"] = [{"kind": e.kind, "action": e.action, "pre": [str(l) for l in e.pre],
                          "before": e.before or None, "why": e.why} for e in out.edits]
        data["diff"] = repair.diff(args.model, original, text)
        lines.append("%s: repaired with %d edit%s (%d candidate models checked):"
                     % (args.model, len(out.edits), "" if len(out.edits) == 1 else "s", out.checked))
        for e in out.edits:
            lines.append("  - %s\n    why: %s" % (e.describe(model), e.why))
        lines.append("")
        lines.append(data["diff"].rstrip("\n"))
        lines.append("")
        lines.append("re-checked: every premise of Theorem 1 holds; convergence follows (verified).")
        if args.output:
            write_output(args.output, text)
            lines.append("written: %s" % args.output)
    else:
        failing = [c for c, st in out.remaining.items() if st != "holds"]
        lines.append("%s: %s after %d candidate models (failing now: %s)." % (
            args.model, "no repair found" if out.status == "none" else
            "search bound reached: unknown", out.checked, ", ".join(failing)))
        for b in out.blockers:
            lines.append("  - " + b)
    out_text = dump_json(data) if args.json else "\n".join(lines) + "\n"
    write_output(None, out_text)
    return {"nothing": EXIT_OK, "repaired": EXIT_OK, "none": EXIT_VIOLATED}.get(out.status, EXIT_UNKNOWN)


def cmd_explain(args) -> int:
    from . import repair
    from . import premises
    from .tree import ACTION, KIND_NAMES
    from .suggest import action_node_argument
    model, tree = load_tree(args)
    k = action_node_argument(tree, args.node, "btmc explain")
    if not 0 <= k < len(tree):
        raise UsageError("btmc explain: node %d does not exist (the tree has nodes 0..%d)" % (k, len(tree) - 1))
    if tree.kind[k] != ACTION:
        raise UsageError("btmc explain: node %d is a %s (%s), not an action node; action nodes: %s"
                         % (k, KIND_NAMES[tree.kind[k]], tree.label(k),
                            ", ".join(str(i) for i in tree.action_nodes[:20])))
    found = premises.run(tree)
    info = repair.explain(tree, k, found.checks)
    info["dead"] = k in found.dead_nodes
    if args.json:
        write_output(None, dump_json(info))
        return EXIT_OK
    lines = ["%s, action %s%s" % (tree.describe(k), info["action"],
                                  "  (DEAD: never selected in any state of D)" if info["dead"] else ""),
             "  pre %s, post %s, effects %s, changes %s, duration %d"
             % (info["preconditions"] or "[]", info["post"], info["effects"] or "[]",
                info["changes"] or "[]", info["duration"]),
             "", "path from the root:"]
    for depth, p in enumerate(info["path"]):
        lines.append("  %s%d %s %s" % ("  " * depth, p["node"], p["kind"], p["label"]))
    lines.append("")
    if info["acc"]:
        lines.append("ACC (Lemma 2): conditions that must succeed for it to run, besides its preconditions:")
        for a in info["acc"]:
            lines.append("  %s  <- %s" % (a["label"], a["from"]))
    else:
        lines.append("ACC (Lemma 2): none")
    lines.append("")
    lines.append("checks at this node:")
    for cid, c in info["checks"].items():
        lines.append("  %-15s %s" % (cid, c["status"]))
        for msg in c.get("messages", []):
            lines.append("      " + msg)
    write_output(None, "\n".join(lines) + "\n")
    return EXIT_OK
