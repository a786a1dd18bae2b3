#!/usr/bin/env python3
"""spin_vs_btmc.py -- SPIN and btmc side by side on the same models, in the same run (issue 4).

    python benchmarks/spin_vs_btmc.py [--series models,grid,conflict,ladder_b1p1,ladder_b1p2,ladder_b2p2]
                                      [--bounded] [--spin-timeout 300] [--btmc-timeout 600]
                                      [--budget-s 120] [--budget-mb 8192] [--explicit-max 22]
                                      [--no-beyond] [--max-conditions N]
                                      [--out results.jsonl] [--work DIR] [--keep-spin]

Installs nothing.  Needs `spin`, `gcc`, `/usr/bin/time` and `timeout`
(`apt-get install -y spin time`), and btmc importable by the interpreter given
with --python / $BTMC_PYTHON (default: this one; the checkout is put on
PYTHONPATH).

For every model, one after the other:
  1. SPIN:  ../shared/peers/spin/run_spin.sh MODEL.yaml  (property: S0
     eventually, `ltl { <> done }`, `pan -a`), with SPIN_TIMEOUT=--spin-timeout
     and SPIN_MEMLIM_MB=--budget-mb.  With --bounded (or the `bounded` series)
     SPIN_BOUNDED=1: S0 within the Theorem 1 bound (sum of tau).
  2. btmc, default:  python -m btmc check MODEL.yaml --json --no-progress
     (Theorem 1 when every premise holds; otherwise an engine decides).
  3. btmc, state search:  ... --confirm --engine explicit  (the explicit
     engine, even where Theorem 1 decides), only while #conditions <= --explicit-max.

Series (each in order of growing #conditions, the sizes of
../shared/bench/spin_sweep.py; `grid` and `conflict` end with two sizes far
past SPIN, (4,5,2,2) and (1,6,2,2), 5,460 conditions, unless --no-beyond):
  models       the five shipped models (models/*.yaml)
  grid         gen_family.py goals 1-4 x depth 1-4 x branching 1-2 x pre 1-2, converging
  conflict     the same sizes with --conflict (where the generator allows it)
  ladder_b1p1  goals 8..17, depth 1, branching 1, pre 1 (2M conditions)
  ladder_b1p2  goals 6..11, depth 1, branching 1, pre 2 (3M conditions)
  ladder_b2p2  goals 3..7,  depth 1, branching 2, pre 2 (5M conditions)
  bounded      the grid with SPIN_BOUNDED=1

Budget rule (as in spin_sweep.py, per tool and per series): once a run of a
tool exceeds --budget-s seconds (SPIN: pan seconds; btmc: wall seconds) or
--budget-mb MB, or times out, crashes or hits the memory bound, that tool is
"not run" on every later size of the series with as many or more
conditions.  The other tools go on.

Verdicts: SPIN `converges` <-> btmc `checks.convergence.status == holds`,
SPIN `violated` <-> `fails`.  Where both decided and differ the row says
DISAGREE (printed again at the end): a bug in btmc or in the peer.
Ratios: SPIN total s (translate + spin -a + gcc + pan) / btmc wall s (the
whole btmc process), and SPIN pan s / btmc in-process s (the JSON's
`seconds`).  btmc runs from a copy of btmc/ made at the start (--no-snapshot:
the checkout), so every row measures the same code while others edit it.  Memory: SPIN = pan's peak RSS; btmc = the process's peak RSS.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import sys
import tempfile
import time

sys.dont_write_bytecode = True
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import _common as C  # noqa: E402

BEYOND = [(4, 5, 2, 2), (1, 6, 2, 2)]


def configs(series, beyond=True):
    out = []
    if series in ("grid", "conflict", "bounded"):
        for m in range(1, 5):
            for d in range(1, 5):
                for b in (1, 2):
                    for p in (1, 2):
                        if series == "conflict" and m == 1 and (p == 1 or d == 1):
                            continue
                        out.append((m, d, b, p))
        if beyond and series in ("grid", "conflict"):
            out += BEYOND
    elif series == "ladder_b1p1":
        out = [(m, 1, 1, 1) for m in range(8, 18)]
    elif series == "ladder_b1p2":
        out = [(m, 1, 1, 2) for m in range(6, 12)]
    elif series == "ladder_b2p2":
        out = [(m, 1, 2, 2) for m in range(3, 8)]
    else:
        raise SystemExit("spin_vs_btmc.py: unknown series %r" % series)
    out.sort(key=lambda c: (C.sizes(*c)["conditions"], C.sizes(*c)["tree_nodes"]))
    return out


def check_tools():
    missing = [t for t in ("spin", "gcc", "timeout") if shutil.which(t) is None]
    if not os.path.exists("/usr/bin/time"):
        missing.append("/usr/bin/time")
    if missing:
        print("spin_vs_btmc.py: missing %s; install with:\n    apt-get install -y spin time"
              % ", ".join(missing), file=sys.stderr)
        return False
    if not os.path.exists(C.RUN_SPIN):
        print("spin_vs_btmc.py: %s not found" % C.RUN_SPIN, file=sys.stderr)
        return False
    return True


SPIN_KEYS = {"btmc", "name", "description", "conditions", "constraints", "goals", "actions", "disturbances"}


def spin_copy(model, dest):
    """The model without the top-level keys the peer's translator does not
    know (e.g. ``simulation:``, the Pymunk world, which has no part in
    ``convergence``).  Text-level, so the file is otherwise byte for byte
    the same.  Returns (path, dropped keys)."""
    import re
    out, dropped, skipping = [], [], False
    with open(model) as fh:
        for line in fh:
            m = re.match(r"([A-Za-z_][A-Za-z0-9_-]*)\s*:", line)
            if m and not line[0].isspace():
                skipping = m.group(1) not in SPIN_KEYS
                if skipping:
                    dropped.append(m.group(1))
            if not skipping:
                out.append(line)
    if not dropped:
        return model, []
    with open(dest, "w") as fh:
        fh.writelines(out)
    return dest, dropped


def spin_run(model, workdir, args, bounded=False):
    env = dict(os.environ, SPIN_WORKDIR=workdir, SPIN_TIMEOUT=str(int(args.spin_timeout)),
               SPIN_MEMLIM_MB=str(int(args.budget_mb)), SPIN_BOUNDED="1" if bounded else "0")
    r = C.run_measured(["bash", C.RUN_SPIN, model], args.spin_timeout + 600, None, env=env)
    lines = r["stdout"].strip().splitlines()
    final = {}
    if lines and lines[-1].startswith("verdict="):
        final = dict(kv.split("=", 1) for kv in lines[-1].split())
    reason = next((l[len("reason="):] for l in lines if l.startswith("reason=")), "")
    phases = next((l[len("phases="):] for l in lines if l.startswith("phases=")), "")
    ph = {}
    for part in phases.split(","):
        if ":" in part:
            k, v = part.split(":", 1)
            try:
                ph[k] = float(v)
            except ValueError:
                pass
    verdict = final.get("verdict", "error")
    if r["timed_out"]:
        verdict, reason = "error", "run_spin.sh killed after %g s" % (args.spin_timeout + 600)
    out = {"tool": "spin", "bounded": bounded, "verdict": verdict,
           "states": int(float(final.get("states", 0) or 0)),
           "total_s": float(final.get("seconds", r["wall_s"]) or r["wall_s"]), "pan_s": ph.get("pan"),
           "phases": ph, "mem_mb": int(final.get("mem_mb", 0) or 0), "reason": reason,
           "wall_s": round(r["wall_s"], 3)}
    if not args.keep_spin:
        shutil.rmtree(workdir, ignore_errors=True)
    return out


def spin_decided(s):
    return {"converges": "holds", "violated": "fails"}.get(s["verdict"]) if s else None


def btmc_decided(b):
    return b["conv"] if b and b.get("conv") in ("holds", "fails") else None


def agreement(spin, bt):
    a, b = spin_decided(spin), btmc_decided(bt)
    if a is None or b is None:
        return "-"
    if a == b:
        return "yes"
    if a == "holds" and bt.get("kind") == "overrun" and not spin.get("bounded"):
        return "DISAGREE (btmc: overrun of sum tau; SPIN checked 'eventually')"
    return "DISAGREE"


def fmt(v, spec=".2f"):
    return "-" if v is None else format(v, spec)


def fmt_ratio(v):
    if v is None:
        return "-"
    return format(v, ".1f") if v < 10 else format(v, ",.0f")


def ratio(a, b):
    if a is None or b is None or b <= 0:
        return None
    return a / b


HEADER = ("| series | model | cond | nodes | SPIN | states | SPIN s | pan s | SPIN MB | "
          "btmc | by | btmc s | in s | btmc MB | explicit | expl s | expl MB | agree | "
          "SPIN s / btmc s | pan s / in s | SPIN s / expl s |\n"
          "|---|---|--:|--:|---|--:|--:|--:|--:|---|---|--:|--:|--:|---|--:|--:|---|--:|--:|--:|")


def spin_cell(s):
    if s is None:
        return ["not run", "-", "-", "-", "-"]
    v = s["verdict"]
    if v == "error":
        v = "error: " + (s["reason"] or "?")[:40]
    return [v, format(s["states"], ","), fmt(s["total_s"]), fmt(s["pan_s"]), fmt(s["mem_mb"], "d")]


def btmc_cell(b, with_by=True):
    if b is None:
        cells = ["not run", "-", "-", "-", "-"]
        return cells if with_by else [cells[0], cells[2], cells[4]]
    v = b["conv"] if b.get("conv") else b["verdict"]
    if b.get("kind"):
        v += " (%s)" % b["kind"]
    if b.get("error") and b["verdict"] not in ("verified", "violated", "unknown"):
        v = b["verdict"]
    cells = [v, b.get("by") or "-", fmt(b["wall_s"]), fmt(b.get("in_s"), ".3f"), fmt(b["peak_mb"], ".0f")]
    return cells if with_by else [cells[0], cells[2], cells[4]]


def row(rec):
    s, b, e = rec.get("spin"), rec.get("btmc"), rec.get("explicit")
    agree = [agreement(s, b)]
    if e is not None:
        ae = agreement(s, e)
        if ae.startswith("DISAGREE"):
            agree = ["%s; explicit %s" % (agree[0], ae)]
        if btmc_decided(b) and btmc_decided(e) and btmc_decided(b) != btmc_decided(e):
            agree = [agree[0] + "; btmc default != explicit: DISAGREE"]
    r1 = ratio(s["total_s"], b["wall_s"]) if s and b and spin_decided(s) and btmc_decided(b) else None
    r2 = ratio(s["pan_s"], b.get("in_s")) if s and b and spin_decided(s) and btmc_decided(b) else None
    r3 = ratio(s["total_s"], e["wall_s"]) if s and e and spin_decided(s) and btmc_decided(e) else None
    rec["ratio_total_wall"], rec["ratio_pan_in"], rec["ratio_total_explicit"] = r1, r2, r3
    rec["agree"] = agree[0]
    cells = ([rec["series"], rec["model"], format(rec["conditions"], ","), format(rec["tree_nodes"], ",")]
             + spin_cell(s) + btmc_cell(b) + btmc_cell(e, with_by=False) + agree
             + [fmt_ratio(r1), fmt_ratio(r2), fmt_ratio(r3)])
    return "| " + " | ".join(cells) + " |"


class Budget:
    def __init__(self, active=True):
        self.active = active               # the shipped models are not a ladder: no budget rule
        self.wall = {}                     # tool -> #conditions of the first run past the budget

    def skip(self, tool, n):
        return tool in self.wall and n >= self.wall[tool]

    def note(self, tool, n, over):
        if over and self.active and tool not in self.wall:
            self.wall[tool] = n


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    ap.add_argument("--series", default="models,grid,conflict,ladder_b1p1,ladder_b1p2,ladder_b2p2")
    ap.add_argument("--bounded", action="store_true", help="also run the `bounded` series (SPIN_BOUNDED=1)")
    ap.add_argument("--spin-timeout", type=float, default=300.0, help="pan wall-clock limit per run (s)")
    ap.add_argument("--btmc-timeout", type=float, default=600.0, help="btmc wall-clock limit per run (s)")
    ap.add_argument("--budget-s", type=float, default=120.0)
    ap.add_argument("--budget-mb", type=float, default=8192.0,
                    help="memory budget (MB): pan's -DMEMLIM and btmc's address-space cap")
    ap.add_argument("--explicit-max", type=int, default=22,
                    help="run the explicit engine only up to this many conditions")
    ap.add_argument("--no-beyond", action="store_true", help="no sizes far past SPIN in grid/conflict")
    ap.add_argument("--max-conditions", type=int, default=None, help="skip larger sizes entirely")
    ap.add_argument("--no-spin", action="store_true", help="btmc only (e.g. to re-time btmc rows)")
    ap.add_argument("--python", default=None, help="interpreter for btmc (default $BTMC_PYTHON or this one)")
    ap.add_argument("--work", default=os.path.join(tempfile.gettempdir(), "btmc-spin-vs-btmc"))
    ap.add_argument("--keep-spin", action="store_true", help="keep SPIN's work directories (pan.c, trails)")
    ap.add_argument("--out", default=None, help="append JSON lines here")
    ap.add_argument("--no-snapshot", action="store_true",
                    help="run btmc from the checkout (default: from a copy of btmc/ made at the start)")
    ap.add_argument("--report", default=None, metavar="RESULTS.jsonl",
                    help="run nothing: print the tables and summaries of a results file")
    ap.add_argument("--min-conditions", type=int, default=0,
                    help="with --report: rows of gen_family series with fewer conditions are summed up "
                         "in one line instead of shown")
    args = ap.parse_args(argv)
    if args.report:
        return print_report(args.report, args)
    if not args.no_spin and not check_tools():
        return 2
    args.python = args.python or C.default_python()
    os.makedirs(args.work, exist_ok=True)
    series_list = [s for s in args.series.split(",") if s]
    if args.bounded and "bounded" not in series_list:
        series_list.append("bounded")

    mach, out = C.start(args.python, args.work, args.no_snapshot, args.out)
    print("SPIN vs btmc, %s; %s CPUs (%s), %s; %s; %s; load average %s" % (
        mach["date"], mach["nproc"], mach["cpu"], mach["mem"], mach["python"],
        mach["spin"], mach["loadavg"]))
    print("btmc %s (sources %s) from %s" % (mach.get("btmc_head"), mach.get("btmc_sha256", "-"),
                                           mach["btmc_path"]))
    records = []
    for series in series_list:
        print("\n### series: %s\n" % series)
        print(HEADER)
        sys.stdout.flush()
        budget = Budget(series != "models")
        if series == "models":
            items = [(name, os.path.join(C.MODELS, name + ".yaml"), None) for name in C.SHIPPED]
        else:
            items = []
            for cfg in configs(series, not args.no_beyond):
                conflict = series == "conflict"
                name = "fam_m%d_d%d_b%d_p%d%s" % (cfg + ("_conflict" if conflict else "",))
                items.append((name, None, cfg))
        for name, path, cfg in items:
            conflict = series == "conflict"
            bounded = series == "bounded"
            if cfg is not None:
                sz = C.sizes(*cfg)
                n_cond, n_nodes = sz["conditions"], sz["tree_nodes"]
                if args.max_conditions is not None and n_cond > args.max_conditions:
                    continue
                path = C.gen_model(os.path.join(args.work, name + ".yaml"), *cfg, conflict=conflict)
            else:
                n_cond = n_nodes = None
            rec = {"kind": "row", "series": series, "model": name, "path": path,
                   "gen": C.gen_command(*cfg, conflict) if cfg else None, "bounded": bounded,
                   "load_before": C.loadavg(), "date": time.strftime("%Y-%m-%d %H:%M:%S")}
            # btmc default first only to learn the size of a shipped model; otherwise SPIN first
            s = b = e = None
            if cfg is None:
                b = C.btmc_run(path, (), args.btmc_timeout, args.budget_mb, args.python)
                n_cond, n_nodes = b["conditions"] or 0, b["nodes"] or 0
            if not args.no_spin and not budget.skip("spin", n_cond):
                spath, dropped = spin_copy(path, os.path.join(args.work, name + ".spin.yaml"))
                s = spin_run(spath, os.path.join(args.work, "spin_" + name + ("_b" if bounded else "")),
                             args, bounded)
                if dropped:
                    s["dropped_keys"] = dropped
                budget.note("spin", n_cond, s["verdict"] == "error" or (s["pan_s"] or 0) > args.budget_s
                            or s["mem_mb"] > args.budget_mb)
            if cfg is not None and not budget.skip("btmc", n_cond):
                b = C.btmc_run(path, (), args.btmc_timeout, args.budget_mb, args.python)
            if b is not None:
                budget.note("btmc", n_cond, b["verdict"] in ("timeout", "crash") or b["wall_s"] > args.budget_s
                            or b["peak_mb"] > args.budget_mb)
            if n_cond <= args.explicit_max and not budget.skip("explicit", n_cond):
                e = C.btmc_run(path, ("--confirm", "--engine", "explicit"), args.btmc_timeout,
                               args.budget_mb, args.python)
                budget.note("explicit", n_cond, e["verdict"] in ("timeout", "crash")
                            or e["wall_s"] > args.budget_s or e["peak_mb"] > args.budget_mb)
            rec.update(conditions=n_cond, tree_nodes=n_nodes, spin=s, btmc=b, explicit=e)
            print(row(rec))
            sys.stdout.flush()
            records.append(rec)
            if out:
                out.write(json.dumps(rec) + "\n")
                out.flush()
        if budget.wall:
            print("\nBudget: " + "; ".join("%s not run from %d conditions on" % (t, n)
                                            for t, n in budget.wall.items()))
    report(records, args)
    return 1 if any("DISAGREE" in r["agree"] for r in records) else 0


def print_report(path, args):
    records, machines = [], []
    with open(path) as fh:
        for line in fh:
            r = json.loads(line)
            (machines if r.get("kind") == "machine" else records).append(r)
    for m in machines:
        print("%s: %s CPUs (%s), %s; %s; %s; btmc %s (sources %s); load average %s; %s" % (
            m["date"], m["nproc"], m["cpu"], m["mem"], m["python"], m["spin"], m.get("btmc_head"),
            m.get("btmc_sha256", "-"), m["loadavg"], " ".join(m.get("argv", []))))
    for series in dict.fromkeys(r["series"] for r in records):
        rs = [r for r in records if r["series"] == series]
        print("\n#### series: %s\n" % series)
        small = [r for r in rs if series != "models" and r["conditions"] < args.min_conditions]
        if small:
            def rng(vals, spec=".2f"):
                vals = [v for v in vals if v is not None]
                return "-" if not vals else "%s-%s" % (format(min(vals), spec), format(max(vals), spec))
            agree = sum(1 for r in small if r["agree"] == "yes")
            print("%d sizes below %d conditions (%d-%d conditions, %d-%d nodes): verdicts agree on %d of %d; "
                  "SPIN %s s (pan %s s), btmc %s s, explicit engine %s s; SPIN/btmc %s.\n" % (
                      len(small), args.min_conditions, min(r["conditions"] for r in small),
                      max(r["conditions"] for r in small), min(r["tree_nodes"] for r in small),
                      max(r["tree_nodes"] for r in small), agree, len(small),
                      rng(r["spin"]["total_s"] for r in small if r.get("spin")),
                      rng(r["spin"]["pan_s"] for r in small if r.get("spin")),
                      rng(r["btmc"]["wall_s"] for r in small if r.get("btmc")),
                      rng(r["explicit"]["wall_s"] for r in small if r.get("explicit")),
                      rng((r.get("ratio_total_wall") for r in small), ".1f")))
        print(HEADER)
        for r in rs:
            if r not in small:
                print(row(r))
    report(records, args)
    return 0


def report(records, args):
    print("\n### Largest size decided within 600 s (wall, whole run), per tool and series\n")
    print("| series | SPIN | btmc default | btmc explicit |")
    print("|---|---|---|---|")
    for series in dict.fromkeys(r["series"] for r in records):
        cells = []
        for tool, key in (("spin", "total_s"), ("btmc", "wall_s"), ("explicit", "wall_s")):
            best = None
            for r in records:
                x = r.get(tool)
                if r["series"] != series or x is None:
                    continue
                ok = (spin_decided(x) if tool == "spin" else btmc_decided(x)) and x[key] <= 600
                if ok and (best is None or (r["conditions"], r["tree_nodes"]) > (best["conditions"], best["tree_nodes"])):
                    best = r
            cells.append("-" if best is None else "%s: %s cond, %s nodes, %.2f s" % (
                best["model"], format(best["conditions"], ","), format(best["tree_nodes"], ","),
                best[tool][key]))
        print("| %s | %s |" % (series, " | ".join(cells)))
    print("\n### Speed-up at the largest size SPIN decided, per series\n")
    for series in dict.fromkeys(r["series"] for r in records):
        rs = [r for r in records if r["series"] == series and r.get("spin") and spin_decided(r["spin"])]
        if not rs:
            continue
        r = max(rs, key=lambda r: (r["conditions"], r["tree_nodes"], r["spin"]["total_s"]))
        print("- %s, %s (%d conditions, %d nodes): SPIN %.2f s (pan %.2f s, %d MB) vs btmc %s s "
              "(in %s s, %s MB): %sx end to end, %sx pan vs in-process%s" % (
                  series, r["model"], r["conditions"], r["tree_nodes"], r["spin"]["total_s"],
                  r["spin"]["pan_s"] or 0, r["spin"]["mem_mb"], fmt(r["btmc"] and r["btmc"]["wall_s"]),
                  fmt(r["btmc"] and r["btmc"].get("in_s"), ".3f"), fmt(r["btmc"] and r["btmc"]["peak_mb"], ".0f"),
                  fmt_ratio(r.get("ratio_total_wall")), fmt_ratio(r.get("ratio_pan_in")),
                  "" if not r.get("explicit") else "; explicit engine %.2f s (%sx)" % (
                      r["explicit"]["wall_s"], fmt_ratio(r.get("ratio_total_explicit")))))
    bad = [r for r in records if "DISAGREE" in r["agree"]]
    if bad:
        print("\n### DISAGREE\n")
        for r in bad:
            print("DISAGREE %s (%s): SPIN %s / btmc %s / explicit %s" % (
                r["model"], r["gen"] or r["path"], json.dumps(r["spin"]), json.dumps(r["btmc"]),
                json.dumps(r["explicit"])))
    crashes = [(r["model"], t, r[t]) for r in records for t in ("btmc", "explicit")
               if r.get(t) and (r[t]["verdict"] == "crash" or (r[t].get("error") and r[t]["verdict"] != "timeout"))]
    if crashes:
        print("\n### btmc crashes\n")
        for model, tool, x in crashes:
            print("- %s (%s): rc=%s after %.1f s: %s" % (model, tool, x["rc"], x["wall_s"],
                                                        (x["error"] or "").splitlines()[-1:]))


if __name__ == "__main__":
    sys.exit(main())
