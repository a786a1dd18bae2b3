"""Shared helpers of the benchmark scripts (not part of btmc).

* ``run_measured``: run a command as a child process with a wall-clock
  timeout and an address-space cap, and return its exit status, wall seconds
  and peak resident memory (``os.wait4``'s ``ru_maxrss`` of that one child:
  the same number ``/usr/bin/time -v`` prints as "Maximum resident set size").
* ``btmc_run``: ``python -m btmc check FILE --json --no-progress [...]`` measured
  that way, with the interesting keys of the JSON pulled out.
* ``gen_model``: write a model of the synthetic family (``gen_models.py family``).
* ``machine``: the machine description recorded with every result file.
"""

from __future__ import annotations

import json
import os
import platform
import resource
import shutil
import signal
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)                                   # the btmc checkout
SHARED = next((p for p in (os.path.normpath(os.path.join(ROOT, *[".."] * up, "shared")) for up in (1, 2))
               if os.path.isdir(p)), os.path.normpath(os.path.join(ROOT, "..", "shared")))   # the SPIN peer; a worktree: ../../shared
GEN_MODELS = os.path.join(HERE, "gen_models.py")
RUN_SPIN = os.path.join(SHARED, "peers", "spin", "run_spin.sh")
MODELS = os.path.join(ROOT, "models")
SHIPPED = ["mobile_manipulator", "fire_alarm", "door_dashed", "door_dotted", "exclusive_goals"]

sys.dont_write_bytecode = True           # no __pycache__ next to the scripts
sys.path.insert(0, HERE)
import gen_models  # noqa: E402


def sizes(m, d, b, p):
    return gen_models.family_sizes(m, d, b, p)


def default_python() -> str:
    """The interpreter that runs btmc: $BTMC_PYTHON, else this one."""
    return os.environ.get("BTMC_PYTHON", sys.executable)


def run_measured(cmd, timeout: float, mem_cap_mb: float | None = None, env=None,
                 stdout_path: str | None = None, cwd=None) -> dict:
    """Run ``cmd``; kill its whole process group after ``timeout`` seconds.

    ``mem_cap_mb`` sets RLIMIT_AS in the child (an allocation past it fails
    inside the child instead of the kernel's OOM killer picking a victim on a
    shared machine).  Returns rc (None on timeout), timed_out, wall_s,
    peak_mb (child's ru_maxrss), user_s, sys_s, stdout (text; or the path when
    stdout_path is given), stderr (last 4000 characters)."""
    def limit():
        if mem_cap_mb:
            cap = int(mem_cap_mb * 1024 * 1024)
            resource.setrlimit(resource.RLIMIT_AS, (cap, cap))

    out_fh = open(stdout_path, "wb") if stdout_path else tempfile.TemporaryFile()
    err_fh = tempfile.TemporaryFile()
    t0 = time.perf_counter()
    proc = subprocess.Popen(cmd, stdout=out_fh, stderr=err_fh, env=env, cwd=cwd,
                            start_new_session=True, preexec_fn=limit)
    timed_out = False
    status = ru = None
    while True:
        pid, st, usage = os.wait4(proc.pid, os.WNOHANG)
        if pid:
            status, ru = st, usage
            break
        if time.perf_counter() - t0 > timeout:
            timed_out = True
            try:
                os.killpg(proc.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            _, status, ru = os.wait4(proc.pid, 0)
            break
        time.sleep(0.02)
    wall = time.perf_counter() - t0
    rc = os.waitstatus_to_exitcode(status)
    proc.returncode = rc                  # reaped by wait4: keep Popen from trying again
    try:                                  # stray grandchildren of a killed run
        os.killpg(proc.pid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):
        pass
    err_fh.seek(0)
    stderr = err_fh.read().decode("utf-8", "replace")[-4000:]
    err_fh.close()
    if stdout_path:
        out_fh.close()
        stdout = stdout_path
    else:
        out_fh.seek(0)
        stdout = out_fh.read().decode("utf-8", "replace")
        out_fh.close()
    return {"rc": None if timed_out else rc, "timed_out": timed_out, "wall_s": wall,
            "peak_mb": ru.ru_maxrss / 1024.0, "user_s": ru.ru_utime, "sys_s": ru.ru_stime,
            "stdout": stdout, "stderr": stderr}


def gen_model(path: str, m: int, d: int, b: int, p: int, conflict: bool = False, seed: int = 0) -> str:
    with open(path, "w") as fh:
        fh.write(gen_models.family_text(m, d, b, p, conflict, seed))
    return path


def gen_command(m, d, b, p, conflict=False, seed=0) -> str:
    return "gen_models.py family --goals %d --depth %d --branching %d --pre %d%s --seed %d" % (
        m, d, b, p, " --conflict" if conflict else "", seed)


def snapshot_btmc(dest_root: str) -> dict:
    """Copy the checkout's ``btmc`` package to ``dest_root/btmc`` so that one
    benchmark run measures one version of the code (others edit the checkout
    while it runs).  Returns {"pythonpath", "sha256" of the sources, "head"}."""
    import hashlib
    src = os.path.join(ROOT, "btmc")
    dest = os.path.join(dest_root, "btmc")
    if os.path.exists(dest):
        shutil.rmtree(dest)
    shutil.copytree(src, dest, ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
    h = hashlib.sha256()
    for dirpath, dirnames, filenames in os.walk(dest):
        dirnames.sort()
        for f in sorted(filenames):
            p = os.path.join(dirpath, f)
            h.update(os.path.relpath(p, dest).encode())
            with open(p, "rb") as fh:
                h.update(fh.read())
    head = _cmd_out(["git", "-C", ROOT, "rev-parse", "--short", "HEAD"])
    dirty = _cmd_out(["git", "-C", ROOT, "status", "--porcelain", "--", "btmc"])
    return {"pythonpath": dest_root, "sha256": h.hexdigest()[:16],
            "head": head + (" + uncommitted changes in btmc/" if dirty else "")}


BTMC_PATH = None      # set by start(): where ``import btmc`` finds the package (default: the checkout)


def btmc_run(model: str, extra=(), timeout: float = 600, mem_cap_mb: float | None = 8192,
             python: str | None = None, path: str | None = None) -> dict:
    """One ``btmc check`` process, measured.  Keys: cmd, rc, timed_out, wall_s,
    peak_mb, verdict, by, conv (convergence status), kind (counterexample kind),
    nodes, conditions, sum_tau, in_s (the JSON's own ``seconds``: the checks
    and engines, without interpreter start, model loading and tree building),
    failed (premises that fail), error (stderr tail when there is no JSON).
    ``path``: the directory holding the ``btmc`` package to run (default: the
    snapshot, else this checkout)."""
    python = python or default_python()
    cmd = [python, "-m", "btmc", "check", model, "--json", "--no-progress"] + list(extra)
    env = dict(os.environ)
    first = path or BTMC_PATH or ROOT
    env["PYTHONPATH"] = first + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    # cwd: ``python -m`` puts the working directory first on sys.path, so run
    # where ``btmc/`` is the package we mean to measure
    r = run_measured(cmd, timeout, mem_cap_mb, env=env, cwd=first)
    out = {"cmd": "python -m btmc check %s --json --no-progress%s" % (
               os.path.basename(model), "".join(" " + a for a in extra)),
           "rc": r["rc"], "timed_out": r["timed_out"], "wall_s": round(r["wall_s"], 3),
           "peak_mb": round(r["peak_mb"], 1), "cpu_s": round(r["user_s"] + r["sys_s"], 2),
           "verdict": None, "by": None, "conv": None, "kind": None, "nodes": None,
           "conditions": None, "sum_tau": None, "in_s": None, "failed": [], "error": None}
    try:
        data = json.loads(r["stdout"])
    except ValueError:
        data = None
    if data is None and r["rc"] == 2:
        out["verdict"] = "input error"
        out["error"] = r["stderr"].strip()[-1500:]
        return out
    if data is None:
        out["verdict"] = "timeout" if r["timed_out"] else "crash"
        out["error"] = r["stderr"].strip()[-1500:] or ("killed after %g s" % timeout if r["timed_out"] else
                                                      "exit %s, no output" % r["rc"])
        return out
    conv = data.get("checks", {}).get("convergence", {})
    fails = conv.get("failures") or []
    kind = None
    if fails and isinstance(fails[0].get("witness"), dict):
        kind = fails[0]["witness"].get("kind")
    tree = data.get("tree", {})
    out.update(verdict=data.get("verdict"), by=conv.get("by"), conv=conv.get("status"), kind=kind,
               nodes=tree.get("nodes"), conditions=tree.get("conditions"), sum_tau=tree.get("sum_tau"),
               in_s=data.get("seconds"),
               failed=[c for c, v in data.get("checks", {}).items()
                       if v.get("status") == "fails" and c != "convergence"],
               confirmed_by=conv.get("confirmed_by"), note=conv.get("note"),
               regions=data.get("regions"), engine=(data.get("stats") or {}).get("engine"))
    if r["rc"] not in (0, 1, 3):
        out["error"] = r["stderr"].strip()[-1500:]
    return out


def emit(records: list, rec: dict, line: str, out) -> None:
    """Keep ``rec``, print its Markdown ``line`` at once, append it to ``out`` (JSON lines)."""
    records.append(rec)
    print(line)
    sys.stdout.flush()
    if out:
        out.write(json.dumps(rec) + "\n")
        out.flush()


def loadavg() -> str:
    try:
        return "%.2f %.2f %.2f" % os.getloadavg()
    except OSError:
        return "?"


def _cmd_out(cmd) -> str:
    try:
        p = subprocess.run(cmd, capture_output=True, text=True, timeout=20)
        return (p.stdout or p.stderr).strip()
    except (OSError, subprocess.SubprocessError):
        return "not available"


def machine(python: str | None = None) -> dict:
    python = python or default_python()
    cpu = "?"
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    mem = "?"
    try:
        with open("/proc/meminfo") as fh:
            mem = "%.1f GiB" % (int(fh.readline().split()[1]) / 1024 / 1024)
    except (OSError, ValueError, IndexError):
        pass
    spin = _cmd_out(["spin", "-V"]) if shutil.which("spin") else "not installed"
    gcc = _cmd_out(["gcc", "--version"]).splitlines()[0] if shutil.which("gcc") else "not installed"
    return {"date": time.strftime("%Y-%m-%d %H:%M:%S %Z"), "nproc": os.cpu_count(), "cpu": cpu,
            "mem": mem, "os": platform.platform(), "python": _cmd_out([python, "--version"]),
            "spin": spin, "gcc": gcc, "loadavg": loadavg()}


def start(python: str | None, work: str, no_snapshot: bool, out_path: str | None):
    """A sweep's set-up: the machine's description, btmc snapshotted into
    ``work`` (unless ``no_snapshot``: the checkout as it is), and the results
    file opened for appending with the machine line first.  Returns
    ``(machine, file or None)``."""
    global BTMC_PATH
    mach = machine(python)
    if not no_snapshot:
        snap = snapshot_btmc(os.path.join(work, "btmc-snapshot"))
        BTMC_PATH = snap["pythonpath"]
        mach.update(btmc_sha256=snap["sha256"], btmc_head=snap["head"], btmc_path=snap["pythonpath"])
    else:
        mach.update(btmc_head=_cmd_out(["git", "-C", ROOT, "rev-parse", "--short", "HEAD"]), btmc_path=ROOT)
    out = open(out_path, "a") if out_path else None
    if out:
        out.write(json.dumps(dict(mach, kind="machine", argv=sys.argv[1:])) + "\n")
        out.flush()
    return mach, out
