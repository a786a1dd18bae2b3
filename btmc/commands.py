"""The core sub-commands: ``tree``, ``acc``, ``andor``, ``check``, ``trace``."""

from __future__ import annotations

import argparse
import os
import sys

from . import analysis, backchain, render
from .argtypes import jobs, positive_int, seconds
from .errors import EXIT_OK, EXIT_UNKNOWN, EXIT_VIOLATED, UsageError
from .model import load
from .output import dump_json, write_output
from .pool import default_jobs
from .vocabulary import Status, Verdict

TELEO_AUTO_MAX = 100      # = btmc.verdict.TELEO_AUTO_MAX (not imported: the CLI starts without z3)

def add_model_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("model", metavar="MODEL", nargs="?", help="model file (YAML, docs/model-format.md), "
                   "or a BehaviorTree.CPP XML file btmc exported (its TreeNodesModel carries the model)")
    p.add_argument("--tree", metavar="FILE.xml", help="the BehaviorTree.CPP v4 XML tree to use instead of "
                   "building one: checked against MODEL's action library (docs/export.md)")
    p.add_argument("--pddl", nargs=2, metavar=("DOMAIN", "PROBLEM"),
                   help="read the action library from PDDL instead of a model file (docs/pddl.md)")
    p.add_argument("--mutex", metavar="FILE", help="with --pddl: constraints over ground or lifted atoms")
    p.add_argument("--distinct", action="store_true",
                   help="with --pddl: distinct parameters take distinct objects")
    p.add_argument("--prune", action="store_true",
                   help="with --pddl: drop ground actions whose precondition contradicts itself or a mutex")
    p.add_argument("--max-nodes", type=positive_int, default=backchain.DEFAULT_MAX_NODES, metavar="N",
                   help="stop when backward chaining would build more than N nodes "
                        "(default %(default)s)")
    p.add_argument("--prune-dead", action="store_true", default=None,
                   help="do not expand literals whose PPA options the tick can never enter (the tree "
                        "ticks the same; only dead nodes go; docs/design.md); the default with --pddl")
    p.add_argument("--no-prune-dead", action="store_false", dest="prune_dead",
                   help="expand every literal Algorithm 1 expands (the default for model files)")
    from .pddl.commands import add_grounding_arguments
    add_grounding_arguments(p)


def load_model(args):
    """The model of a command line: MODEL, or --pddl DOMAIN PROBLEM."""
    pddl = getattr(args, "pddl", None)
    if (args.model is None) == (pddl is None):
        raise UsageError("btmc %s: give a MODEL file or --pddl DOMAIN PROBLEM (one of them)" % args.command)
    if pddl is None:
        if args.mutex or args.distinct or args.prune or getattr(args, "naive_grounding", False) \
                or getattr(args, "no_invariants", False):
            raise UsageError("btmc %s: --mutex, --distinct, --prune, --naive-grounding and "
                             "--no-invariants go with --pddl" % args.command)
        return load(args.model)
    from .pddl import load_pddl
    from .pddl.commands import grounding_options
    options = dict({"mutex": args.mutex, "distinct": args.distinct, "prune": args.prune}, **grounding_options(args))
    model = load_pddl(pddl[0], pddl[1], **options)
    model.source = {"pddl": [pddl[0], pddl[1]], "options": options}    # how traces load it again
    return model


def _prune_dead(args, model) -> bool:
    """``--prune-dead`` / ``--no-prune-dead``; on by default for PDDL (docs/pddl.md)."""
    prune_dead = getattr(args, "prune_dead", None)
    if prune_dead is None:
        prune_dead = getattr(model, "pddl", None) is not None
    return prune_dead


def load_tree(args):
    """The model and its tree: ``--tree FILE.xml`` (or MODEL an exported XML),
    else Algorithm 1 on the model."""
    from .export.btcpp_read import load_tree_file
    loaded = load_tree_file(args, load_model)
    if loaded is not None:
        return loaded
    model = load_model(args)
    return model, backchain.build(model, max_nodes=args.max_nodes, prune_dead=_prune_dead(args, model))


def load_tree_or_lazy(args):
    """``(model, tree, reason)``: the built tree, or, for a model with
    ``initial`` whose tree is larger than ``--max-nodes`` or
    ``--region-max-nodes``, the implicit tree (btmc.lazy) and why the
    region-wide checks do not run."""
    from .errors import ResourceLimit
    from .export.btcpp_read import load_tree_file
    loaded = load_tree_file(args, load_model)             # --tree FILE.xml, or MODEL an exported XML
    if loaded is not None:
        return loaded + ("",)
    model = load_model(args)
    prune = _prune_dead(args, model)
    region_max = getattr(args, "region_max_nodes", None)
    bound, option = args.max_nodes, "--max-nodes"
    if model.initial is not None and region_max is not None and region_max < bound:
        bound, option = region_max, "--region-max-nodes"
    try:
        return model, backchain.build(model, max_nodes=bound, prune_dead=prune), ""
    except ResourceLimit:
        if model.initial is None:
            raise
        from .lazy import LazyTree
        lazy = LazyTree(model, prune)
        return model, lazy, ("the whole tree has %s nodes, more than %s %s: the region-wide checks need "
                             "it built, the run from the initial states does not (raise %s to run them)"
                             % (format(len(lazy), ","), option, format(bound, ","), option))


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

    register_check(sub)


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
        out = render.tree_text(tree) + "\n" + "".join("note: %s\n" % n for n in notes) + \
            render.tree_legend() + "\n"
    write_output(None, out)
    return EXIT_OK


def _flat(args, tree) -> int:
    """Section IV-D: the flattened form over the reachable action nodes, and
    the teleo-reactive check of each row."""
    from .deviations import backchained_shape
    if not backchained_shape(tree):
        raise UsageError("btmc tree --flatten: the flattened form (Section IV-D) selects like the tree only "
                         "on trees shaped as Algorithm 1 builds them; this one is not (btmc check lists where)")
    from .flatten import flatten, teleo_reactive
    from .queries import Queries
    dead = set(Queries(tree).check_reachable())
    live = [k for k in tree.action_nodes if k not in dead]
    rows = flatten(tree, live)
    tr = {r.node: r for r in teleo_reactive(tree, live)}
    model = tree.model
    if args.format == "json":
        out = dump_json({"goals": [str(g) for g in model.goals], "dead_nodes": sorted(dead), "rows": [
            {"node": r.node, "action": tree.action(r.node).id, "success": [str(x) for x in r.success],
             "failure": [str(x) for x in r.failure], "teleo_reactive": tr[r.node].status,
             "witness": tr[r.node].witness} for r in rows]})
    else:
        lines = ["Fallback                                   (Section IV-D, Fig. 9; dead nodes left out)",
                 "    Sequence(%s)  -> Success" % ", ".join(model.label(g) for g in model.goals)]
        for r in rows:
            conds = ", ".join(model.label(x) for x in r.success) or "true"
            red = "; must fail: %s" % ", ".join(model.label(x) for x in r.failure) if r.failure else ""
            lines.append("    Sequence(%s -> %s)%s" % (conds, tree.describe(r.node), red))
        bad = [r for r in rows if tr[r.node].status == Status.FAILS]
        lines.append("")
        lines.append("teleo-reactive check ([10], [11]): does completing each action make a row to its left hold?")
        for r in rows:
            t = tr[r.node]
            lines.append("    %-45s %s" % (tree.describe(r.node), t.status))
        if bad:
            lines.append("%d of %d rows do not reach a row to their left: the teleo-reactive progress "
                         "argument does not apply; Theorem 1's ranking over the backward chained tree "
                         "(btmc check) is what proves convergence." % (len(bad), len(rows)))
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


# ---------------------------------------------------------------------------
# btmc check
# ---------------------------------------------------------------------------

def register_check(sub) -> None:
    from .checkinfo import check_epilog
    p = sub.add_parser("check", help="all checks of Theorem 1 and the closed-loop convergence check",
                       epilog=check_epilog(), formatter_class=argparse.RawDescriptionHelpFormatter)
    add_model_arguments(p)
    p.add_argument("--json", action="store_const", const="json", dest="format", help="same as --format json")
    p.add_argument("--format", choices=("text", "json", "sarif"), default="text")
    p.add_argument("--timeout", type=seconds, metavar="S", help="bound each solver call (-> unknown)")
    p.add_argument("--time-budget", type=seconds, metavar="S",
                   help="bound the whole run; what is not decided in time is unknown")
    p.add_argument("--engine", choices=("auto", "explicit", "symbolic", "bdd"), default="auto",
                   help="closed-loop engine when one runs (auto: by predicted cost, explicit while cheap, "
                        "bdd past it, BMC only past the engine budget)")
    p.add_argument("--premises", choices=("auto", "z3", "bdd"), default="auto",
                   help="who decides Theorem 1's premises (auto: BDDs where Z3 is predicted slow)")
    p.add_argument("--confirm", action="store_true",
                   help="run an engine even when Theorem 1 already decides convergence")
    p.add_argument("--regions", choices=("auto", "always", "never"), default="auto",
                   help="compute the region of attraction (auto: when the engine is predicted cheap)")
    p.add_argument("--engine-budget", type=seconds, default=300.0, metavar="S",
                   help="seconds the symbolic engine may take before convergence is unknown (default 300)")
    p.add_argument("--jobs", type=jobs, default=None, metavar="N",
                   help="worker processes for the per-node queries (default: the cores available)")
    p.add_argument("--region-max-nodes", type=positive_int, default=backchain.REGION_MAX_NODES, metavar="N",
                   help="with an initial key: build the whole tree for the region-wide checks only up to N "
                        "nodes (default %(default)s); past it, from-initial runs on the implicit tree")
    p.add_argument("--no-planner", action="store_true",
                   help="with --pddl: do not run pyperplan to compare its plan with the tree's (docs/pddl.md)")
    p.add_argument("--planner-time", type=seconds, default=60.0, metavar="S",
                   help="with --pddl: seconds pyperplan may search (default 60; then its answer is unknown)")
    p.add_argument("--verdict", choices=("auto", "region"), default="auto",
                   help="with an initial key: the verdict of from-initial (auto, docs/spec.md section 7) "
                        "or the region-wide one over S0^AO (region)")
    p.add_argument("--trace-out", metavar="DIR", help="write every counterexample as a JSON trace into DIR")
    p.add_argument("--report", metavar="FILE.html",
                   help="also write the HTML report: one self-contained page (docs/report.md)")
    p.add_argument("--fail-on-disturbance", action="store_true",
                   help="exit 1 when a disturbance is not rejected")
    p.add_argument("--teleo-reactive", choices=("auto", "always", "never"), default="auto",
                   help="also report the teleo-reactive check of the flattened form (Section IV-D); "
                        "auto: trees with at most %d action nodes" % TELEO_AUTO_MAX)
    p.add_argument("--no-progress", action="store_true", help="no progress display on stderr")
    p.set_defaults(func=cmd_check)

    p = sub.add_parser("trace", help="traces: btmc trace show FILE")
    tsub = p.add_subparsers(dest="trace_command", metavar="SUBCOMMAND")
    tsub.required = True
    show = tsub.add_parser("show", help="a trace as a table: tick, action, what changed")
    show.add_argument("file", metavar="FILE")
    show.add_argument("--model", metavar="MODEL", help="the model (default: the trace's model_file)")
    show.add_argument("--tree", metavar="FILE.xml", help="the BehaviorTree.CPP XML tree the trace was "
                      "found on (btmc check --tree)")
    show.add_argument("--max-nodes", type=positive_int, default=backchain.DEFAULT_MAX_NODES,
                      help=argparse.SUPPRESS)
    show.set_defaults(func=cmd_trace_show)


def cmd_check(args) -> int:
    from . import verdict as V
    from .progress import Progress
    from .trace import report_traces
    model, tree, reason = load_tree_or_lazy(args)
    progress = Progress(enabled=False if args.no_progress else None)
    opts = V.Options(timeout=args.timeout, time_budget=args.time_budget, engine=args.engine,
                     premises=args.premises, confirm=args.confirm, regions=args.regions, progress=progress,
                     engine_budget=args.engine_budget, teleo_reactive=args.teleo_reactive,
                     verdict=args.verdict, jobs=args.jobs or default_jobs())
    try:
        report = V.run_lazy(tree, opts, reason) if reason else V.run(tree, opts)
        if getattr(model, "pddl", None) is not None:          # the run from :init as a plan
            from .pddl.plans import attach
            progress("pyperplan", 0, 1)
            attach(report, planner=not args.no_planner, time_limit=args.planner_time)
    finally:
        progress.close()
    if args.format == "json":
        out = dump_json(report.to_json())
    elif args.format == "sarif":
        from .export.sarif import to_sarif
        out = dump_json(to_sarif(report))
    else:
        out = render.check_text(report)
        from .terminal import colour_check, colour_wanted
        if colour_wanted(sys.stdout):
            out = colour_check(out)
    page = None
    if args.report:
        from .report import check_page
        page = check_page(report)
    if args.trace_out:
        from .traceset import write_traces
        for line in write_traces(args.trace_out, model, report_traces(report)):
            print(line, file=sys.stderr)
    if page is not None:
        write_output(args.report, page)
        print("btmc: wrote %s" % args.report, file=sys.stderr)
    write_output(None, out)
    verdict = report.verdict
    if verdict == Verdict.VIOLATED:
        return EXIT_VIOLATED
    if args.fail_on_disturbance and any(v.status == "not rejected" for v in report.disturbances.values()):
        return EXIT_VIOLATED
    return EXIT_OK if verdict == Verdict.VERIFIED else EXIT_UNKNOWN


def _trace_tree(args, data, shown):
    """The model and tree a trace was written for: ``--model``, else the
    trace's ``source`` (PDDL files and options, pruning) or ``model_file``
    (never standard input on a trace's say-so).  A tree too large to build
    is the implicit one (btmc.lazy).  ``shown`` names the trace in errors."""
    from .errors import InputError, ResourceLimit
    source = data.get("source") if isinstance(data, dict) and isinstance(data.get("source"), dict) else {}
    pddl = source.get("pddl")
    if args.model is None and isinstance(pddl, list) and len(pddl) == 2:
        for path in pddl:
            if not isinstance(path, str) or not os.path.exists(path):
                raise InputError(shown, 1, "source", "PDDL file %r not found: use --model MODEL" % (path,))
        from .pddl import load_pddl
        options = source.get("options") if isinstance(source.get("options"), dict) else {}
        model = load_pddl(pddl[0], pddl[1], **options)
    else:
        model_path = args.model or (data.get("model_file") if isinstance(data, dict) else None)
        if model_path == "-" and not args.model:
            raise InputError(shown, 1, "model_file", "the trace's model was read from standard input: "
                             "use --model MODEL")
        if not model_path or not isinstance(model_path, str):
            raise InputError(shown, 1, "model_file", "the trace names no model file: use --model MODEL")
        if not os.path.exists(model_path):
            raise InputError(shown, 1, "model_file", "model file %r not found: use --model MODEL" % model_path)
        from .export.btcpp_read import read_tree
        from .export.btcpp_xml import looks_like_xml
        xml_model = looks_like_xml(model_path)        # found by btmc check FILE.xml: model and tree
        if getattr(args, "tree", None) or xml_model:
            tree = read_tree(args.tree or model_path, None if xml_model else load(model_path), args.max_nodes)
            return tree.model, tree
        model = load(model_path)
    prune = bool(source.get("prune_dead", False))
    try:
        return model, backchain.build(model, max_nodes=args.max_nodes, prune_dead=prune)
    except ResourceLimit:
        from .lazy import LazyTree
        return model, LazyTree(model, prune)


def cmd_trace_show(args) -> int:
    from . import trace as T
    from .inputs import display_name
    data = T.read_json(args.file)
    shown = display_name(args.file)
    model, tree = _trace_tree(args, data, shown)
    tr = T.from_json(data, tree, shown)
    lines = ["trace: %s, %s (%s), model %s" % (shown, tr.kind, tr.check, model.name)]
    if isinstance(data, dict) and data.get("model_sha256") and data["model_sha256"] != model.sha256:
        lines.append("warning: the model file changed since the trace was written")
    lines.append(render.trace_text(tr, tree))
    if tr.message:
        lines.append(tr.message)
    problems = T.validate(tr, tree) if tr.kind != "simulation" else []
    for p in problems:
        lines.append("INVALID: %s" % p)
    write_output(None, "\n".join(lines) + "\n")
    return 1 if problems else EXIT_OK
