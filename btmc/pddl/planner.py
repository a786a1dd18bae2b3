"""A real planner on the same PDDL files: pyperplan, an optional extra
(``pip install 'btmc[planner]'``; docs/pddl.md, "Plans").

:func:`solve` runs pyperplan in a child process (``python -m
btmc.pddl.planner DOMAIN PROBLEM SEARCH``) with a wall-clock limit and an
optional memory cap, so a planner that runs long is stopped and says
``unknown``.  The searches offered are complete: ``bfs`` (breadth-first) and
``astar`` (A* with the admissible LM-cut heuristic) find a shortest plan,
``gbfs`` (greedy best-first with h^FF) a plan fast.  When a complete search
exhausts the reachable states the problem is ``unsolvable``: proved, not
guessed.  Anything else (a timeout, pyperplan not installed, a domain it cannot
read) is ``unknown``.  Every plan returned has been checked with
:func:`btmc.pddl.plan.validate_files`::

    from btmc.pddl.planner import solve
    r = solve("domain.pddl", "problem.pddl", time_limit=60)
    r.status, r.length, r.plan        # "solved", 6, ["(unstack c a)", ...]
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from dataclasses import dataclass, field

SEARCHES = ("astar", "bfs", "gbfs")


@dataclass(frozen=True)
class PlannerResult:
    """``status``: ``solved``, ``unsolvable`` or ``unknown``; ``plan``: the
    steps in PDDL form when solved; ``seconds``: wall clock; ``message``: why,
    in one line."""

    status: str
    plan: tuple[str, ...] | None
    seconds: float
    search: str
    message: str = ""
    optimal: bool = field(default=False)

    @property
    def length(self) -> int | None:
        return None if self.plan is None else len(self.plan)


def available() -> bool:
    """Whether pyperplan can be imported."""
    try:
        import pyperplan  # noqa: F401
    except ImportError:
        return False
    return True


def solve(domain: str, problem: str, time_limit: float = 60.0, search: str = "astar",
          memory_mb: float | None = 2048) -> PlannerResult:
    """Plan with pyperplan (module docstring)."""
    if search not in SEARCHES:
        raise ValueError("search must be one of %s" % ", ".join(SEARCHES))
    t0 = time.perf_counter()
    if not available():
        return PlannerResult("unknown", None, 0.0, search, "pyperplan is not installed: "
                             "pip install 'btmc[planner]'")

    def limit():                                   # in the child: never above a cap btmc runs under
        if memory_mb:
            import resource
            cap = int(memory_mb * 1024 * 1024)
            soft, hard = resource.getrlimit(resource.RLIMIT_AS)
            cap = min([cap] + [x for x in (soft, hard) if x != resource.RLIM_INFINITY])
            resource.setrlimit(resource.RLIMIT_AS, (cap, hard))

    cmd = [sys.executable, "-m", "btmc.pddl.planner", domain, problem, search]
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(p for p in sys.path if p))
    from .. import interrupt
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=limit, env=env)
    with proc, interrupt.child(proc):                # a signal stops pyperplan too (btmc.interrupt)
        try:
            stdout, stderr = proc.communicate(timeout=time_limit)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.communicate()
            return PlannerResult("unknown", None, time.perf_counter() - t0, search,
                                 "pyperplan found no plan within %g s" % time_limit)
        except BaseException:
            proc.kill()
            raise
    seconds = time.perf_counter() - t0
    try:
        data = json.loads(stdout.strip().splitlines()[-1])
    except (ValueError, IndexError):
        tail = (stderr.strip().splitlines() or ["exit status %d" % proc.returncode])[-1]
        return PlannerResult("unknown", None, seconds, search, "pyperplan failed: %s" % tail[:200])
    if data["status"] != "solved":
        return PlannerResult(data["status"], None, seconds, search, data.get("message", ""))
    plan = tuple(data["plan"])
    from .plan import validate_files
    check = validate_files(domain, problem, plan)
    if not check.valid:
        return PlannerResult("unknown", None, seconds, search,
                             "pyperplan's plan does not validate: %s" % check.message)
    return PlannerResult("solved", plan, seconds, search, "plan of %d steps" % len(plan),
                         optimal=search in ("astar", "bfs"))


def _child(domain: str, problem: str, search: str) -> dict:
    """In the child process: parse, ground and search with pyperplan."""
    import logging
    logging.disable(logging.CRITICAL)
    from pyperplan import grounding
    from pyperplan.heuristics.lm_cut import LmCutHeuristic
    from pyperplan.heuristics.relaxation import hFFHeuristic
    from pyperplan.pddl.parser import Parser
    from pyperplan.search import astar_search, breadth_first_search, greedy_best_first_search
    import tempfile
    from .lenient import cost_free_files
    with tempfile.TemporaryDirectory(prefix="btmc-plan-") as tmp:
        parser = Parser(*cost_free_files([domain, problem], tmp))        # pyperplan reads no costs
        task = grounding.ground(parser.parse_problem(parser.parse_domain()))
    if search == "bfs":
        plan = breadth_first_search(task)
    elif search == "astar":
        plan = astar_search(task, LmCutHeuristic(task))
    else:
        plan = greedy_best_first_search(task, hFFHeuristic(task))
    if plan is None:
        return {"status": "unsolvable", "message": "pyperplan's %s search exhausted the "
                "reachable states" % search}
    return {"status": "solved", "plan": [op.name for op in plan]}


if __name__ == "__main__":
    print(json.dumps(_child(sys.argv[1], sys.argv[2], sys.argv[3])))
