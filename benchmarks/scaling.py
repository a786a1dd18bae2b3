#!/usr/bin/env python3
"""scaling.py -- is ``btmc check`` linear in the tree, for two versions side by side (issue 19).

    python benchmarks/scaling.py [--code NAME=DIR ...] [--chain N,N,...] [--family M,D,B,P ...]
                                 [--timeout S] [--repeat N] [--out results.jsonl] [--plot FILE.png]
    python benchmarks/scaling.py --report results.jsonl [--plot FILE.png]

Series:

* ``linear``: the deep linear chain, ``gen_models.py chain --actions N``
  (default N = 1,000, 2,000, 4,000, 8,000: 4,002 .. 32,002 nodes, one
  condition per action; every ACC holds the whole root path);
* ``family``: ``gen_models.py family --goals M --depth D --branching B --pre P``
  shapes given with --family (default 4,5,2,2: 12,281 nodes), one point each.

Every size is run once per ``--code`` (NAME=DIR: the directory holding the
``btmc`` package, e.g. ``old=/tmp/old`` from ``git worktree add /tmp/old
a3bb61f``, and ``new=.``), the versions alternating size by size, so that
their ratio is measured under the same load; the command of each run is

    PY -m btmc check MODEL.yaml --json --no-progress --jobs 1

One Markdown row per run (wall s = the whole process, cpu s = user + system,
in s = the JSON's own ``seconds``, peak MB = maximum resident set size), then
the log-log least-squares exponent of each series and version (sizes of at
least 1,000 nodes, as benchmarks/family.py fits) and the new/old ratios.
--plot draws wall and in-process seconds against tree nodes, log-log (matplotlib).
Results are appended as JSON lines to --out.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time

sys.dont_write_bytecode = True
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import _common as C  # noqa: E402
import gen_models  # noqa: E402
from family import FIT_MIN_NODES, fit_exponent  # noqa: E402

CHAIN = (1000, 2000, 4000, 8000)
HEADER = ("| series | size | code | tree nodes | verdict | wall s | cpu s | in s | peak MB | load |\n"
          "|---|---|---|--:|---|--:|--:|--:|--:|--:|")


def model(series: str, size, work: str) -> tuple[str, str]:
    """The model file and the generator's command line of one size."""
    if series == "linear":
        path = os.path.join(work, "chain_%d.yaml" % size)
        if not os.path.exists(path):
            with open(path, "w") as fh:
                fh.write(gen_models.chain_text(size))
        return path, "gen_models.py chain --actions %d" % size
    m, d, b, p = size
    path = os.path.join(work, "family_%d_%d_%d_%d.yaml" % size)
    if not os.path.exists(path):
        C.gen_model(path, m, d, b, p)
    return path, C.gen_command(m, d, b, p)


def label(r) -> str:
    return str(r["size"]) if r["series"] == "linear" else ",".join(map(str, r["size"]))


def row(r) -> str:
    f = lambda v: "-" if v is None else "%.2f" % v      # noqa: E731
    return "| %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |" % (
        r["series"], label(r), r["code"], format(r["tree_nodes"] or 0, ","), r["verdict"], f(r["wall_s"]),
        f(r["cpu_s"]), f(r["in_s"]), "%.0f" % r["peak_mb"], r["load"])


def summary(records, out=sys.stdout) -> None:
    ok = [r for r in records if r["verdict"] in ("verified", "violated") and r["tree_nodes"]]
    codes = list(dict.fromkeys(r["code"] for r in records))
    print("\n#### Linearity (log-log least-squares exponent k in seconds ~ nodes^k, sizes >= %d nodes)\n"
          % FIT_MIN_NODES, file=out)
    print("| series | code | sizes | nodes | k (wall s) | k (cpu s) | k (in s) |\n|---|---|--:|---|--:|--:|--:|",
          file=out)
    for series in dict.fromkeys(r["series"] for r in ok if r["series"] == "linear"):   # family: one point a shape
        for code in codes:
            rs = [r for r in ok if r["series"] == series and r["code"] == code and r["tree_nodes"] >= FIT_MIN_NODES]
            if len(rs) < 2:
                continue
            ks = [fit_exponent([(r["tree_nodes"], r[key]) for r in rs]) for key in ("wall_s", "cpu_s", "in_s")]
            print("| %s | %s | %d | %s-%s | %s |" % (
                series, code, len(rs), format(min(r["tree_nodes"] for r in rs), ","),
                format(max(r["tree_nodes"] for r in rs), ","),
                " | ".join("-" if k is None else "%.2f" % k for k in ks)), file=out)
    if len(codes) >= 2:
        base, other = codes[0], codes[-1]
        print("\n#### %s / %s, wall seconds (same run)\n" % (other, base), file=out)
        print("| series | size | tree nodes | %s wall s | %s wall s | ratio |\n|---|---|--:|--:|--:|--:|"
              % (base, other), file=out)
        by = {(r["series"], label(r), r["code"]): r for r in ok}
        for (series, size, code), r in by.items():
            if code != base or (series, size, other) not in by:
                continue
            o = by[(series, size, other)]
            print("| %s | %s | %s | %.2f | %.2f | %.2f |" % (series, size, format(r["tree_nodes"], ","),
                                                          r["wall_s"], o["wall_s"], o["wall_s"] / r["wall_s"]),
                  file=out)


def plot(records, path) -> None:
    """Two log-log panels, wall seconds (the whole process) and in-process
    seconds (the JSON's own), against tree nodes; one line per version."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    ok = [r for r in records if r["verdict"] in ("verified", "violated") and r["tree_nodes"]]
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.4))
    marks = "osv^D"
    for ax, key, what in zip(axes, ("wall_s", "in_s"), ("wall seconds (whole process)", "in-process seconds")):
        for n, code in enumerate(dict.fromkeys(r["code"] for r in ok)):
            for series, style in (("linear", "-"), ("family", "none")):
                rs = sorted((r for r in ok if r["code"] == code and r["series"] == series and r[key]),
                            key=lambda r: r["tree_nodes"])
                if not rs:
                    continue
                xs, ys = [r["tree_nodes"] for r in rs], [r[key] for r in rs]
                fit = [(x, y) for x, y in zip(xs, ys) if x >= FIT_MIN_NODES]
                k = fit_exponent(fit) if len(fit) >= 2 and series == "linear" else None
                name = "%s, %s%s" % ("chain" if series == "linear" else "family " + " ".join(label(r) for r in rs),
                                     code, "" if k is None else " (k = %.2f)" % k)
                ax.plot(xs, ys, linestyle=style, marker=marks[n % len(marks)], label=name, color="C%d" % n,
                        fillstyle="full" if series == "linear" else "none", markersize=7)
        pts = [r for r in ok if r[key]]
        if pts:
            lo, hi = min(r["tree_nodes"] for r in pts), max(r["tree_nodes"] for r in pts)
            y0 = min(r[key] for r in pts)
            ax.plot([lo, hi], [y0, y0 * hi / lo], ":", color="grey", label="slope 1")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("tree nodes")
        ax.set_ylabel(what)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle("btmc check --jobs 1, the versions alternating in one run")
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def parse_family(text):
    parts = tuple(int(x) for x in text.split(","))
    if len(parts) != 4 or min(parts) < 1:
        raise argparse.ArgumentTypeError("--family takes M,D,B,P")
    return parts


def parse_code(text):
    name, sep, path = text.partition("=")
    if not sep or not os.path.isdir(os.path.join(path, "btmc")):
        raise argparse.ArgumentTypeError("--code takes NAME=DIR, DIR holding the btmc package")
    return name, os.path.abspath(path)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    ap.add_argument("--code", type=parse_code, action="append", default=[], metavar="NAME=DIR",
                    help="a version to run (repeatable; default: this checkout as 'this')")
    ap.add_argument("--chain", default=",".join(map(str, CHAIN)), help="chain actions, comma separated ('' for none)")
    ap.add_argument("--family", type=parse_family, action="append", default=None, metavar="M,D,B,P")
    ap.add_argument("--timeout", type=float, default=600.0)
    ap.add_argument("--mem-cap-mb", type=float, default=8192.0)
    ap.add_argument("--work", default=None)
    ap.add_argument("--out", default=None)
    ap.add_argument("--plot", default=None, metavar="FILE.png")
    ap.add_argument("--report", default=None, metavar="RESULTS.jsonl",
                    help="run nothing: print and plot a results file")
    args = ap.parse_args(argv)
    if args.report:
        with open(args.report) as fh:
            records = [json.loads(line) for line in fh if line.strip()]
        records = [r for r in records if r.get("kind") == "run"]
        print(HEADER)
        for r in records:
            print(row(r))
        summary(records)
        if args.plot:
            plot(records, args.plot)
        return 0
    codes = args.code or [("this", C.ROOT)]
    plan = [("linear", int(n)) for n in args.chain.split(",") if n.strip()]
    plan += [("family", f) for f in (args.family if args.family is not None else [(4, 5, 2, 2)])]
    work = args.work or tempfile.mkdtemp(prefix="btmc-scaling-")
    os.makedirs(work, exist_ok=True)
    mach = C.machine()
    heads = {name: C._cmd_out(["git", "-C", path, "rev-parse", "--short", "HEAD"]) for name, path in codes}
    out = open(args.out, "a") if args.out else None
    if out:
        out.write(json.dumps(dict(mach, kind="machine", codes=dict(codes), heads=heads, argv=sys.argv[1:])) + "\n")
    print("btmc scaling, %s; %s CPUs, %s; load average %s; %s" % (
        mach["date"], mach["nproc"], mach["python"], mach["loadavg"],
        ", ".join("%s = %s (%s)" % (n, p, heads[n]) for n, p in codes)))
    print()
    print(HEADER)
    records = []
    for series, size in plan:
        path, gen = model(series, size, work)
        for name, code in codes:
            load = C.loadavg().split()[0]
            r = C.btmc_run(path, ["--jobs", "1"], args.timeout, args.mem_cap_mb, path=code)
            rec = {"kind": "run", "series": series, "size": size, "code": name, "gen": gen,
                   "tree_nodes": r["nodes"], "verdict": r["verdict"], "wall_s": r["wall_s"], "cpu_s": r["cpu_s"],
                   "in_s": r["in_s"], "peak_mb": r["peak_mb"], "load": load, "cmd": r["cmd"],
                   "date": time.strftime("%Y-%m-%d %H:%M:%S")}
            C.emit(records, rec, row(rec), out)
    summary(records)
    if args.plot:
        plot(records, args.plot)
    return 0


if __name__ == "__main__":
    sys.exit(main())
