#!/usr/bin/env python3
"""pddl.py -- btmc on the real planning problems of tests/fixtures/pddl (issue 12).

    python benchmarks/pddl.py [--only DOMAIN[/PROBLEM] ...] [--timeout S] [--mem-cap-mb MB]
                              [--planner-time S] [--out results.jsonl] [--no-snapshot]
                              [--work DIR] [--python PY]

For every instance (tests/fixtures/pddl/README.md lists them and their
sources) it prints one Markdown row of the table in docs/pddl.md:

* ground atoms and actions before (naive: every atom, every parameter tuple)
  and after (the model btmc builds by default), and the model's constraints
  (inferred invariants), from an import in this process;
* tree nodes: the tree ``btmc check --pddl`` builds (pruning of dead
  expansions on, the default), counted without building it (``>N``: a lower
  bound, the count stopped at its budget);
* ``btmc check --pddl DOMAIN PROBLEM --json --no-progress`` as a child process
  with a wall-clock limit (``--timeout``, default 60 s) and an address-space
  cap (``--mem-cap-mb``, default 1024): wall seconds, peak RSS (``os.wait4``
  ru_maxrss, /usr/bin/time -v's "Maximum resident set size"), the region-wide
  verdict and the checks that do not hold; the ``from-initial`` check's verdict
  and plan length when the JSON has one (``checks["from-initial"]``), else "-";
* pyperplan's plan length (A* with LM-cut: a shortest plan) within
  ``--planner-time`` (default 60 s), validated against the PDDL semantics.

Speeds are stated against a baseline measured in the same run: ``btmc check
models/mobile_manipulator.yaml`` (the column "x base" is wall / baseline wall).
Results are appended to benchmarks/results/pddl.jsonl (one JSON object per
row, the machine first).
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import os
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
# this file is named pddl.py: keep its directory off sys.path, or it would shadow
# the pddl package that btmc's import uses
sys.path[:] = [p for p in sys.path if os.path.abspath(p or os.curdir) != HERE]
for _up in ("..", os.path.join("..", ".."), os.path.join("..", "..", "..")):
    # _common imports ../shared/bench/gen_family.py; from a git worktree it is further up
    _bench = os.path.normpath(os.path.join(HERE, _up, "shared", "bench"))
    if os.path.exists(os.path.join(_bench, "gen_family.py")):
        sys.path.append(_bench)
        break
_spec = importlib.util.spec_from_file_location("_common", os.path.join(HERE, "_common.py"))
C = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(C)
sys.path[:] = [p for p in sys.path if os.path.abspath(p or os.curdir) != HERE]   # _common put it back

FIX = os.path.join(C.ROOT, "tests", "fixtures", "pddl")
INSTANCES = [
    ("blocksworld", "probBLOCKS-2-0"), ("blocksworld", "probBLOCKS-3-0"),
    ("blocksworld", "probBLOCKS-3-1"), ("blocksworld", "probBLOCKS-4-0"),
    ("blocksworld", "probBLOCKS-4-1"), ("blocksworld", "probBLOCKS-4-2"),
    ("gripper", "prob-1ball"), ("gripper", "prob-2balls"), ("gripper", "prob01"),
    ("logistics", "probLOGISTICS-1city-1pkg"), ("logistics", "probLOGISTICS-2city-1pkg"),
    ("logistics", "probLOGISTICS-4-0"),
    ("miconic", "s1-0"), ("miconic", "s1-1"), ("miconic", "s2-0"),
    ("visitall", "problem02-half"), ("visitall", "problem02-full"),
    ("ferry", "p-2locs-1car"), ("ferry", "p-3locs-2cars"), ("ferry", "p-10locs-5cars"),
    ("hanoi", "pfile1"), ("hanoi", "pfile2"), ("hanoi", "pfile3"),
]
SUSSMAN = os.path.join(C.ROOT, "models", "pddl", "blocksworld")


def files(domain: str, problem: str) -> tuple[str, str]:
    if domain == "sussman":
        return os.path.join(SUSSMAN, "domain.pddl"), os.path.join(SUSSMAN, "sussman.pddl")
    return os.path.join(FIX, domain, "domain.pddl"), os.path.join(FIX, domain, problem + ".pddl")


def sizes(domain_file: str, problem_file: str) -> dict:
    """Grounding counts and the tree size, in this process (cheap)."""
    from btmc import backchain
    from btmc.pddl import ground
    from btmc.treesize import count
    g = ground(domain_file, problem_file)
    c = count(g.model, backchain.achievers(g.model), prune_dead=True)
    naive = g.info.steps[0]
    return {"naive_atoms": naive[1], "naive_actions": naive[2],
            "atoms": len(g.model.conditions), "actions": len(g.model.actions),
            "constraints": len(g.model.constraints), "tree_nodes": c.nodes,
            "tree_exact": c.exact}


def check(domain_file: str, problem_file: str, timeout: float, mem_cap_mb: float,
          python: str, extra=()) -> dict:
    cmd = [python, "-m", "btmc", "check", "--pddl", domain_file, problem_file, "--json",
           "--no-progress"] + list(extra)
    env = dict(os.environ)
    first = C.BTMC_PATH or C.ROOT
    env["PYTHONPATH"] = first + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    r = C.run_measured(cmd, timeout, mem_cap_mb, env=env, cwd=first)
    out = {"wall_s": round(r["wall_s"], 2), "peak_mb": round(r["peak_mb"], 1), "rc": r["rc"],
           "timed_out": r["timed_out"], "verdict": None, "failing": [], "from_initial": None,
           "tree_plan": None, "error": None}
    try:
        data = json.loads(r["stdout"])
    except ValueError:
        data = None
    if data is None:
        tail = (r["stderr"].strip().splitlines() or [""])[-1]
        out["verdict"] = ("timeout" if r["timed_out"] else "refused" if r["rc"] == 3 else
                          "out of memory" if "MemoryError" in r["stderr"] else "error")
        out["error"] = tail[:300]
        return out
    checks = data.get("checks", {})
    out["verdict"] = data.get("region_verdict", data.get("verdict"))    # over S0^AO, not from :init
    out["failing"] = [k for k, v in checks.items() if v.get("status") not in ("holds", None)
                      and k != "from-initial"]
    if data.get("stats", {}).get("engine") == "lazy":                 # the tree was not built
        out["failing"] = ["not built: %s nodes" % format(data["tree"]["nodes"], ",")]
    initial = checks.get("from-initial")
    if isinstance(initial, dict):
        out["from_initial"] = initial.get("status")
        if initial.get("status") == "holds":
            out["tree_plan"] = len(initial.get("run") or [])
        elif initial.get("failures"):
            out["from_initial"] += " (%s)" % initial["failures"][0]["witness"].get("kind", "?")
    return out


def planner_length(domain_file: str, problem_file: str, seconds: float):
    from btmc.pddl.planner import solve
    r = solve(domain_file, problem_file, time_limit=seconds, search="astar")
    return r.length if r.status == "solved" else r.status


def row(name: str, s: dict, c: dict, base: float, plan) -> str:
    tree = format(s["tree_nodes"], ",") if s["tree_exact"] else ">" + format(s["tree_nodes"], ",")
    verdict = c["verdict"] + (" (%s)" % ", ".join(c["failing"]) if c["failing"] else "")
    if c["verdict"] == "refused":
        verdict = "refused (--max-nodes)"
    return ("| %s | %s / %s | %d / %d | %d | %s | %.1f | %.1f | %.0f | %s | %s | %s / %s |"
            % (name, format(s["naive_atoms"], ","), format(s["naive_actions"], ","), s["atoms"],
               s["actions"], s["constraints"], tree, c["wall_s"], c["wall_s"] / base,
               c["peak_mb"], verdict, c["from_initial"] or "-",
               c["tree_plan"] if c["tree_plan"] is not None else "-", plan))


HEADER = ("| instance | naive atoms / actions | model atoms / actions | D | tree nodes | wall s "
          "| x base | peak MB | region-wide verdict | from :init | plan: tree / pyperplan |\n"
          "|---|--:|--:|--:|--:|--:|--:|--:|---|---|--:|")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--only", nargs="*", default=None, metavar="DOMAIN[/PROBLEM]")
    ap.add_argument("--timeout", type=float, default=60.0)
    ap.add_argument("--mem-cap-mb", type=float, default=1024.0)
    ap.add_argument("--planner-time", type=float, default=60.0)
    ap.add_argument("--out", default=os.path.join(HERE, "results", "pddl.jsonl"))
    ap.add_argument("--no-snapshot", action="store_true")
    ap.add_argument("--work", default=None)
    ap.add_argument("--python", default=None)
    args = ap.parse_args(argv)
    python = args.python or C.default_python()
    work = args.work or tempfile.mkdtemp(prefix="btmc-pddl-bench-")
    mach, out = C.start(python, work, args.no_snapshot, args.out)
    sys.path.insert(0, C.BTMC_PATH or C.ROOT)
    print("machine: %s, %s cores, load %s, btmc %s" % (mach["cpu"], mach["nproc"], mach["loadavg"],
                                                      mach.get("btmc_head")))
    base = C.btmc_run(os.path.join(C.ROOT, "models", "mobile_manipulator.yaml"), python=python,
                      timeout=120)["wall_s"]
    print("baseline: btmc check models/mobile_manipulator.yaml %.2f s\n" % base)
    print(HEADER)
    cases = [("sussman", "sussman")] + INSTANCES
    for domain, problem in cases:
        name = domain if domain == "sussman" else "%s/%s" % (domain, problem)
        if args.only and not any(name == o or name.startswith(o + "/") for o in args.only):
            continue
        d, p = files(domain, problem)
        s = sizes(d, p)
        c = check(d, p, args.timeout, args.mem_cap_mb, python)
        plan = planner_length(d, p, args.planner_time)
        print(row(name, s, c, base, plan), flush=True)
        if out:
            out.write(json.dumps(dict(kind="row", instance=name, baseline_s=base, planner=plan,
                                      **s, **c)) + "\n")
            out.flush()
    if out:
        out.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
