#!/usr/bin/env python3
"""phases.py -- where one `btmc check` spends its time, phase by phase (no profiler overhead).

    python benchmarks/phases.py MODEL.yaml [--repeat N] [--btmc-path DIR]
    python benchmarks/phases.py --gen M,D,B,P [--conflict] [--repeat N]

Runs, in this process, what `btmc check MODEL --json` runs, and wraps each
step with a timer: loading the model, backward chaining (the tree), the
checker's set-up (encoding, ACC, And-Or), reachability, each premise
(goals ... deadlock), the disturbance report, convergence (Theorem 1 or an
engine), the teleo-reactive report (which `btmc check` runs on trees with at
most TELEO_AUTO_MAX (100) action nodes, outside the JSON's `seconds`) and the JSON output.
Prints one Markdown table (seconds per phase, the share of the total).

This uses btmc's internal API (btmc.model.load, btmc.backchain.build,
btmc.checks.Checker, btmc.verdict.run): if those move, update this script;
the other benchmarks only use the command line.  --btmc-path puts another
copy of the package first on sys.path (e.g. the snapshot family.py made).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import tempfile
import time

sys.dont_write_bytecode = True
HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import _common as C  # noqa: E402


def timed(table, name, fn):
    def wrapper(*a, **kw):
        t0 = time.perf_counter()
        try:
            return fn(*a, **kw)
        finally:
            table[name] = table.get(name, 0.0) + time.perf_counter() - t0
    return wrapper


def one_run(path):
    from btmc import backchain, checks, verdict
    from btmc.model import load
    t = {}
    t0 = time.perf_counter()
    model = load(path)
    t["load model"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    tree = backchain.build(model)
    t["backward chaining (tree)"] = time.perf_counter() - t0

    Checker = checks.Checker
    saved = {}
    names = {"check_reachable": "reachability (dead nodes)", "check_goals": "goals",
             "check_objective_acc": "objective-acc", "check_acc_invariance": "acc-invariance",
             "check_assumption_1": "assumption-1", "check_assumption_2": "assumption-2",
             "check_progress": "progress", "check_deadlock": "deadlock",
             "check_disturbances": "disturbance report", "__init__": "checker set-up (encoding, ACC, AO)"}
    for attr, label in names.items():
        if hasattr(Checker, attr):
            saved[attr] = getattr(Checker, attr)
            setattr(Checker, attr, timed(t, label, saved[attr]))
    saved_conv = verdict._convergence
    verdict._convergence = timed(t, "convergence (Theorem 1 / engine)", saved_conv)
    try:
        t0 = time.perf_counter()
        report = verdict.run(tree, verdict.Options())
        t["(verdict.run total = the JSON's seconds)"] = time.perf_counter() - t0
    finally:
        for attr, fn in saved.items():
            setattr(Checker, attr, fn)
        verdict._convergence = saved_conv
    from btmc.commands import TELEO_AUTO_MAX
    if len(tree.action_nodes) <= TELEO_AUTO_MAX:
        try:
            from btmc.flatten import teleo_reactive
            t0 = time.perf_counter()
            live = [k for k in tree.action_nodes if k not in set(report.dead_nodes)]
            report.teleo = teleo_reactive(tree, live)
            t["teleo-reactive report (<= %d action nodes)" % TELEO_AUTO_MAX] = time.perf_counter() - t0
        except ImportError:
            pass
    t0 = time.perf_counter()
    text = json.dumps(report.to_json())
    t["JSON output"] = time.perf_counter() - t0
    info = {"nodes": len(tree), "action_nodes": len(tree.action_nodes),
            "conditions": len(model.conditions), "verdict": report.verdict, "json_chars": len(text)}
    return t, info


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    ap.add_argument("model", nargs="?")
    ap.add_argument("--gen", default=None, metavar="M,D,B,P", help="a gen_family.py size instead of MODEL")
    ap.add_argument("--conflict", action="store_true")
    ap.add_argument("--repeat", type=int, default=1, help="runs (in this process); the median is shown")
    ap.add_argument("--btmc-path", default=None, help="directory holding the btmc package to import")
    args = ap.parse_args(argv)
    sys.path.insert(0, args.btmc_path or C.ROOT)
    if args.gen:
        m, d, b, p = (int(x) for x in args.gen.split(","))
        path = C.gen_model(os.path.join(tempfile.mkdtemp(prefix="btmc-phases-"), "model.yaml"),
                           m, d, b, p, args.conflict)
        title = C.gen_command(m, d, b, p, args.conflict)
    elif args.model:
        path, title = args.model, args.model
    else:
        ap.error("give MODEL or --gen M,D,B,P")
    import btmc
    runs = [one_run(path) for _ in range(args.repeat)]
    info = runs[-1][1]
    keys = list(runs[0][0])
    med = {k: statistics.median(r[0].get(k, 0.0) for r in runs) for k in keys}
    total = sum(v for k, v in med.items() if not k.startswith("(") and k not in (
        "reachability (dead nodes)", "goals", "objective-acc", "acc-invariance", "assumption-1",
        "assumption-2", "progress", "deadlock", "disturbance report", "checker set-up (encoding, ACC, AO)",
        "convergence (Theorem 1 / engine)")) + med.get("(verdict.run total = the JSON's seconds)", 0.0)
    print("%s: %d nodes, %d action nodes, %d conditions, verdict %s; btmc from %s; load %s; median of %d\n"
          % (title, info["nodes"], info["action_nodes"], info["conditions"], info["verdict"],
             os.path.dirname(os.path.dirname(btmc.__file__)), C.loadavg(), len(runs)))
    print("| phase | seconds | share |")
    print("|---|--:|--:|")
    for k in keys:
        print("| %s | %.3f | %.0f%% |" % (k, med[k], 100.0 * med[k] / total if total else 0))
    print("| **total (in process)** | **%.3f** | |" % total)
    return 0


if __name__ == "__main__":
    sys.exit(main())
