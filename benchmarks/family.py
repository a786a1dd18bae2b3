#!/usr/bin/env python3
"""family.py -- btmc by itself on gen_family.py models of growing size (issue 3).

    python benchmarks/family.py [--sizes tiny|small|default|large] [--size M,D,B,P ...]
                                [--no-conflict] [--max-nodes N] [--timeout S]
                                [--mem-cap-mb MB] [--repeat N] [--out results.jsonl]
                                [--python PY] [--btmc-args "..."]

For every size, for the converging model and its --conflict variant (where
gen_family.py allows it), it generates the model with
``benchmarks/gen_models.py family --goals M --depth D --branching B --pre P
[--conflict] --seed 0`` and runs, as a child process,

    PY -m btmc check MODEL.yaml --json --no-progress

(the default check: every premise of Theorem 1, and convergence by Theorem 1
when they all hold, else by an engine), one run at a time, and prints one
Markdown row per run, then a linearity summary.

Columns: wall s = the whole process (interpreter start, model loading, tree
building, checks, JSON); cpu s = user + system CPU of the process (less
sensitive than wall to other load on the machine); in s = the JSON's own
``seconds`` (the checks and the engine, without start-up, loading and tree
building); ms/1k = in s per 1,000 tree nodes; peak MB = the process's maximum
resident set size (``os.wait4`` ru_maxrss, what ``/usr/bin/time -v`` calls
"Maximum resident set size"); load = 1-minute load average before the run.

Size presets (series in order of growing tree nodes):
  tiny     (1,1,1,1), (2,1,1,1)                                 -- the smoke test
  small    depth ladder M=4 B=2 P=2, D=1..4 (41 .. 3,065 nodes)
  default  depth ladder M=4 B=2 P=2, D=1..5 (41 .. 12,281 nodes);
           goals ladder D=5 B=2 P=2, M=1,2,3,4,6,8 (3,071 .. 24,561 nodes);
           other shapes of ~10,000 nodes: (1,6,2,2) deep and bushy, (4,9,1,2) and
           (3,9,2,1) binary, (25,100,1,1) 25 chains of depth 100 (gen_family.py's
           ids grow 6 characters a level; PyYAML refuses keys over 1,024, so depth <= 170)
  large    default + (4,6,2,2) 49,145 nodes, goals ladder M=16, 32 (49,121 and 98,241 nodes)
  stress   two shapes that are not log-depth: chain ladder M=25 B=1 P=1, D=25,50,100,150
           (2,526 .. 15,026 nodes; depth grows), wide ladder D=1 B=1 P=1,
           M=50,100,150,200,250,500,2000 (251 .. 10,001 nodes; goals, hence ACC sizes, grow)

Budget: within a ladder (depth, goals; converging or conflict), once a run
times out or crashes, the larger sizes are recorded as "not run".
The btmc package is copied to the work directory before the first run
(--no-snapshot: use the checkout as it is), so that every row of one
invocation measures the same code while others edit the checkout; the
sources' hash and the git HEAD are printed and recorded.
--max-nodes skips sizes whose tree would have more nodes than that.
Results are appended as JSON lines to --out (one object per run, plus one
"machine" object per invocation).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import shlex
import statistics
import sys
import tempfile
import time

sys.dont_write_bytecode = True
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import _common as C  # noqa: E402

PRESETS = {
    "tiny": [("tiny", (1, 1, 1, 1)), ("tiny", (2, 1, 1, 1))],
    "small": [("depth", (4, d, 2, 2)) for d in range(1, 5)],
}
PRESETS["default"] = ([("depth", (4, d, 2, 2)) for d in range(1, 6)]
                      + [("goals", (m, 5, 2, 2)) for m in (1, 2, 3, 4, 6, 8)]
                      + [("shapes", c) for c in ((1, 6, 2, 2), (4, 9, 1, 2), (3, 9, 2, 1), (25, 100, 1, 1))])
PRESETS["large"] = PRESETS["default"] + [("depth", (4, 6, 2, 2)), ("goals", (16, 5, 2, 2)),
                                         ("goals", (32, 5, 2, 2))]
PRESETS["stress"] = ([("chain", (25, d, 1, 1)) for d in (25, 50, 100, 150)]
                     + [("wide", (m, 1, 1, 1)) for m in (50, 100, 150, 200, 250, 500, 2000)])

LADDERS = ("depth", "goals", "chain", "wide")
FIT_MIN_NODES = 1000       # below, interpreter start-up and fixed costs dominate

HEADER = ("| series | M | D | B | P | conflict | tree nodes | conditions | verdict | by | "
          "wall s | cpu s | in s | ms/1k | peak MB | load | note |\n"
          "|---|--:|--:|--:|--:|---|--:|--:|---|---|--:|--:|--:|--:|--:|--:|---|")


def conflict_allowed(m, d, b, p):
    return not (m == 1 and (p == 1 or d == 1))


def fmt(v, spec=".2f"):
    return "-" if v is None else format(v, spec)


def row(r) -> str:
    note = r.get("note_short", "")
    return "| %s | %d | %d | %d | %d | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |" % (
        r["series"], r["M"], r["D"], r["B"], r["P"], "yes" if r["conflict"] else "no",
        format(r["tree_nodes"], ","), format(r["conditions"], ","), r["verdict"], r.get("by") or "-",
        fmt(r.get("wall_s")), fmt(r.get("cpu_s")), fmt(r.get("in_s")), fmt(r.get("ms_per_1k"), ".0f"),
        fmt(r.get("peak_mb"), ".0f"), r.get("load", "-"), note)


def fit_exponent(points):
    """Least-squares slope of log(seconds) against log(nodes)."""
    pts = [(math.log(n), math.log(s)) for n, s in points if n and s and s > 0]
    if len(pts) < 2:
        return None
    mx = sum(x for x, _ in pts) / len(pts)
    my = sum(y for _, y in pts) / len(pts)
    sxx = sum((x - mx) ** 2 for x, _ in pts)
    if sxx == 0:
        return None
    return sum((x - mx) * (y - my) for x, y in pts) / sxx


def run_size(series, cfg, conflict, args, work):
    m, d, b, p = cfg
    sz = C.sizes(m, d, b, p)
    name = "fam_m%d_d%d_b%d_p%d%s" % (m, d, b, p, "_conflict" if conflict else "")
    path = C.gen_model(os.path.join(work, name + ".yaml"), m, d, b, p, conflict)
    runs = []
    for _ in range(args.repeat):
        load = C.loadavg().split()[0]
        r = C.btmc_run(path, args.btmc_args, args.timeout, args.mem_cap_mb, args.python)
        r["load"] = load
        runs.append(r)
        if r["verdict"] in ("timeout", "crash"):
            break
    last = runs[-1]
    rec = {"kind": "run", "series": series, "M": m, "D": d, "B": b, "P": p, "conflict": conflict,
           "gen": C.gen_command(m, d, b, p, conflict), "tree_nodes": sz["tree_nodes"],
           "conditions": sz["conditions"], "actions": sz["actions"], "repeat": len(runs),
           "verdict": last["verdict"], "by": last["by"], "conv": last["conv"], "cx_kind": last["kind"],
           "failed": last["failed"], "rc": last["rc"], "error": last["error"], "cmd": last["cmd"],
           "load": runs[0]["load"], "date": time.strftime("%Y-%m-%d %H:%M:%S")}
    ok = [r for r in runs if r["verdict"] not in ("timeout", "crash")]
    if ok:
        rec["wall_s"] = round(statistics.median(r["wall_s"] for r in ok), 3)
        rec["cpu_s"] = round(statistics.median(r["cpu_s"] for r in ok), 3)
        rec["in_s"] = round(statistics.median(r["in_s"] for r in ok), 3)
        rec["peak_mb"] = max(r["peak_mb"] for r in ok)
        rec["ms_per_1k"] = round(1e6 * rec["in_s"] / sz["tree_nodes"], 1) if rec["in_s"] is not None else None
        rec["walls"] = [r["wall_s"] for r in ok]
        if ok[-1]["nodes"] is not None and ok[-1]["nodes"] != sz["tree_nodes"]:
            rec["note_short"] = "btmc reports %d nodes" % ok[-1]["nodes"]
    else:
        rec.update(wall_s=last["wall_s"], cpu_s=last["cpu_s"], in_s=None, peak_mb=last["peak_mb"],
                   ms_per_1k=None)
    notes = []
    if rec.get("note_short"):
        notes.append(rec["note_short"])
    if last["failed"]:
        notes.append("fails: " + ", ".join(last["failed"]))
    if last["kind"]:
        notes.append("cx: " + last["kind"])
    if last["verdict"] == "timeout":
        notes.append("killed after %g s" % args.timeout)
    elif last["verdict"] == "input error":
        notes.append("input error (exit 2): %s" % (last["error"] or "").splitlines()[-1:])
    elif last["verdict"] == "crash" or last["error"]:
        notes.append("CRASH rc=%s: %s" % (last["rc"], (last["error"] or "").splitlines()[-1:] or ""))
    expected = "violated" if conflict else "verified"
    if last["verdict"] in ("verified", "violated", "unknown") and last["verdict"] != expected:
        notes.append("UNEXPECTED (gen_family.py says %s)" % expected)
    rec["note_short"] = "; ".join(notes)
    if len(runs) > 1:
        rec["note_short"] += ("; " if rec["note_short"] else "") + "median of %d" % len(runs)
    return rec


def summary(records, out=sys.stdout):
    done = [r for r in records if r.get("in_s") is not None and r["verdict"] in ("verified", "violated")]
    print("\n#### Linearity (log-log least-squares exponent k in seconds ~ nodes^k, sizes >= %d nodes)\n"
          % FIT_MIN_NODES, file=out)
    print("| series | conflict | sizes | nodes | k (in s) | k (cpu s) | k (wall s) | ms/1k nodes (in s), min-max |",
          file=out)
    print("|---|---|--:|---|--:|--:|--:|---|", file=out)
    groups = {}
    for r in done:        # one fit per ladder: sizes of one shape (the `shapes` rows are not a ladder)
        if r["tree_nodes"] >= FIT_MIN_NODES and (r["series"] in LADDERS or r["series"] == "custom"):
            groups.setdefault((r["series"], r["conflict"]), []).append(r)
    for (series, conflict), rs in groups.items():
        if len(rs) < 2:
            continue
        ks = [fit_exponent([(r["tree_nodes"], r[key]) for r in rs]) for key in ("in_s", "cpu_s", "wall_s")]
        per = [r["ms_per_1k"] for r in rs if r.get("ms_per_1k") is not None]
        print("| %s | %s | %d | %s-%s | %s | %s | %s | %.0f-%.0f |" % (
            series, "yes" if conflict else "no", len(rs), format(min(r["tree_nodes"] for r in rs), ","),
            format(max(r["tree_nodes"] for r in rs), ","), *[fmt(k) for k in ks], min(per), max(per)),
            file=out)
    big = [r for r in done if 10000 <= r["tree_nodes"] < 13000]
    if big:
        print("\n#### Issue 3 target: a 10,000-node tree, all checks in < 10 s (wall, whole process) "
              "and < 1 GB\n", file=out)
        for r in sorted(big, key=lambda r: (r["tree_nodes"], r["conflict"])):
            print("- %s (%d,%d,%d,%d)%s, %s nodes: wall %.2f s (cpu %.2f s, in-process %.2f s), %.0f MB, load %s"
                  " -> %s" % (
                      r["series"], r["M"], r["D"], r["B"], r["P"], " conflict" if r["conflict"] else "",
                      format(r["tree_nodes"], ","), r["wall_s"], r["cpu_s"], r["in_s"], r["peak_mb"],
                      r.get("load", "?"),
                      "meets the target" if r["wall_s"] < 10 and r["peak_mb"] < 1024 else "MISSES the target"),
                  file=out)


def report(path):
    records = []
    with open(path) as fh:
        for line in fh:
            r = json.loads(line)
            if r.get("kind") == "machine":
                print("%s: %s CPUs, %s, %s; btmc %s (sources %s); load average %s; %s" % (
                    r["date"], r["nproc"], r["mem"], r["python"], r.get("btmc_head"),
                    r.get("btmc_sha256", "-"), r["loadavg"], " ".join(r.get("argv", []))))
            else:
                records.append(r)
    print()
    print(HEADER)
    for r in records:
        print(row(r))
    summary(records)
    return 0


def parse_size(text):
    parts = [int(x) for x in text.split(",")]
    if len(parts) != 4 or min(parts) < 1:
        raise argparse.ArgumentTypeError("--size takes M,D,B,P (four integers >= 1)")
    return tuple(parts)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    ap.add_argument("--sizes", choices=sorted(PRESETS), default="default")
    ap.add_argument("--size", type=parse_size, action="append", default=[], metavar="M,D,B,P",
                    help="run these sizes instead of a preset (repeatable)")
    ap.add_argument("--no-conflict", action="store_true", help="converging models only")
    ap.add_argument("--conflict-only", action="store_true", help="--conflict models only")
    ap.add_argument("--max-nodes", type=int, default=None, help="skip sizes with more tree nodes")
    ap.add_argument("--timeout", type=float, default=120.0, help="per btmc run, wall seconds (default 120)")
    ap.add_argument("--mem-cap-mb", type=float, default=8192.0,
                    help="address-space cap of each btmc process (RLIMIT_AS, default 8192)")
    ap.add_argument("--repeat", type=int, default=1, help="runs per size; the median is reported")
    ap.add_argument("--python", default=None, help="interpreter that runs btmc (default: $BTMC_PYTHON or this one)")
    ap.add_argument("--btmc-args", default="", help="extra arguments for btmc check, e.g. \"--confirm\"")
    ap.add_argument("--work", default=None, help="directory for the generated models (default: a temp dir)")
    ap.add_argument("--out", default=None, help="append JSON lines here")
    ap.add_argument("--no-snapshot", action="store_true", help="run btmc from the checkout, not a copy")
    ap.add_argument("--report", default=None, metavar="RESULTS.jsonl",
                    help="run nothing: print the table and the summary of a results file")
    args = ap.parse_args(argv)
    if args.report:
        return report(args.report)
    args.btmc_args = shlex.split(args.btmc_args)
    args.python = args.python or C.default_python()
    work = args.work or tempfile.mkdtemp(prefix="btmc-family-")
    os.makedirs(work, exist_ok=True)

    plan = [("custom", s) for s in args.size] if args.size else PRESETS[args.sizes]
    variants = [False, True]
    if args.no_conflict:
        variants = [False]
    if args.conflict_only:
        variants = [True]
    mach, out = C.start(args.python, work, args.no_snapshot, args.out)
    print("btmc family benchmark, %s; %s CPUs, %s, %s; load average %s" % (
        mach["date"], mach["nproc"], mach["mem"], mach["python"], mach["loadavg"]))
    print("btmc %s (sources %s) from %s; models in %s\n" % (
        mach.get("btmc_head"), mach.get("btmc_sha256", "-"), mach["btmc_path"], work))
    print(HEADER)
    sys.stdout.flush()
    records = []
    stopped = {}            # (series, conflict) -> tree nodes of the run past the budget
    seen = set()
    for conflict in variants:
        for series, cfg in sorted(plan, key=lambda sc: (sc[0], C.sizes(*sc[1])["tree_nodes"])):
            if (series, cfg, conflict) in seen:
                continue
            seen.add((series, cfg, conflict))
            m, d, b, p = cfg
            if conflict and not conflict_allowed(m, d, b, p):
                continue
            sz = C.sizes(m, d, b, p)
            base = {"kind": "run", "series": series, "M": m, "D": d, "B": b, "P": p, "conflict": conflict,
                    "tree_nodes": sz["tree_nodes"], "conditions": sz["conditions"],
                    "gen": C.gen_command(m, d, b, p, conflict)}
            if args.max_nodes is not None and sz["tree_nodes"] > args.max_nodes:
                continue
            wall = stopped.get((series, conflict))
            if wall is not None and sz["tree_nodes"] >= wall:
                rec = dict(base, verdict="not run", note_short="past the budget (%s nodes)" % format(wall, ","))
            else:
                rec = run_size(series, cfg, conflict, args, work)
                if rec["verdict"] in ("timeout", "crash") and series in LADDERS:
                    stopped[(series, conflict)] = sz["tree_nodes"]
            C.emit(records, rec, row(rec), out)
    summary(records)
    bad = [r for r in records if "UNEXPECTED" in r.get("note_short", "") or "CRASH" in r.get("note_short", "")]
    if bad:
        print("\n%d run(s) crashed or gave an unexpected verdict: see the note column." % len(bad))
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
