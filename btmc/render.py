"""Plain-text renderings for the terminal: the tree, Table III, the And-Or tree.

Symbols follow py_trees' ASCII display and the paper's Table I: ``[->]``
Sequence, ``[?]`` Fallback, ``( )`` Condition (an oval), ``[ ]`` Action (a box).
"""

from __future__ import annotations

from .analysis import AndOrTree, acc_table
from .tree import ACTION, CONDITION, FALLBACK, SEQUENCE, Tree
from .vocabulary import RunKind, Status

SYMBOLS = {SEQUENCE: "[->]", FALLBACK: "[?]", CONDITION: "( )", ACTION: "[ ]"}
LIST_LIMIT = 10            # longer lists are cut in text output (JSON has everything)
MAX_INDENT = 40            # deeper levels are not indented further: the depth is written out,
                           # so a chain N levels deep prints O(N) text, not O(N^2)


def table(headers: list[str], rows: list[list[str]]) -> str:
    """A left-aligned text table."""
    widths = [max(len(str(x)) for x in col) for col in zip(headers, *rows)] if rows else \
        [len(h) for h in headers]
    fmt = "  ".join("%%-%ds" % w for w in widths)
    lines = [(fmt % tuple(headers)).rstrip(), "  ".join("-" * w for w in widths)]
    lines += [(fmt % tuple(str(x) for x in r)).rstrip() for r in rows]
    return "\n".join(lines)


def indent(depth: int) -> str:
    """Four spaces per level up to :data:`MAX_INDENT` levels; deeper lines
    say their depth instead of indenting further."""
    if depth <= MAX_INDENT:
        return "    " * depth
    return "    " * MAX_INDENT + "(depth %d) " % depth


def tree_text(tree: Tree) -> str:
    width = len(str(len(tree) - 1))
    depth = [0] * len(tree)
    stopped = {r.node for r in tree.recursion}
    lines = []
    for i in range(len(tree)):
        if i:
            depth[i] = depth[tree.parent[i]] + 1
        k = tree.kind[i]
        extra = ""
        if k == ACTION:
            extra = "  (tau %d)" % tree.action(i).duration
        elif k == CONDITION and i in stopped:
            extra = "  (not expanded: achieved by an ancestor PPA)"
        lines.append("%*d  %s%s %s%s" % (width, i, indent(depth[i]), SYMBOLS[k], tree.label(i), extra))
    return "\n".join(lines)


def tree_legend() -> str:
    """What :func:`tree_text`'s symbols and numbers mean (Table I)."""
    names = {SEQUENCE: "Sequence", FALLBACK: "Fallback (PPA: achieves a condition)",
             CONDITION: "Condition", ACTION: "Action"}
    return ("legend: " + ", ".join("%s %s" % (SYMBOLS[k], names[k]) for k in SYMBOLS) +
            "; the number is the node's DFS number (Theorem 1's progress order), "
            "tau its duration in ticks")


def recursion_notes(tree: Tree) -> list[str]:
    out = []
    for r in tree.recursion:
        path = " -> ".join(tree.describe(p) for p in r.ppa_path)
        out.append("%s stays a condition: it is already being achieved on its root path (%s)"
                   % (tree.describe(r.node), path))
    return out


def acc_text(tree: Tree) -> str:
    rows = [[r["node"], r["label"], " AND ".join(r["post_labels"]), " AND ".join(r["acc_labels"]) or "-"]
            for r in acc_table(tree)]
    return table(["node", "action", "objectives (post)", "ACC (Lemma 2)"], rows)


def and_or_text(ao: AndOrTree) -> str:
    nodes = ao.nodes
    depth = [0] * len(nodes)
    lines = []
    for n in nodes:
        for c in n["children"]:
            depth[c] = depth[n["id"]] + 1
        label = n["label"] if n["kind"] == "condition" else n["kind"].upper()
        if n["kind"] == "and" and not n["children"]:
            label += " (no conditions: true)"
        lines.append("%s%s" % (indent(depth[n["id"]]), label))
    return "\n".join(lines)


# ---------------------------------------------------------------------------
# btmc check
# ---------------------------------------------------------------------------

def _where(tree, res) -> str:
    if res.id == "from-initial":
        return _where_initial(res)
    if res.id == "convergence":
        if res.status == Status.HOLDS:
            text = "by Theorem 1 (all premises hold)" if res.by == "theorem-1" else "by the %s engine" % res.by
            if res.confirmed_by:
                text += ", confirmed by the %s engine" % res.confirmed_by
            if res.longest is not None:
                text += "; longest run %d of %d ticks" % (res.longest, res.bound)
            return text
        if res.failures:
            kinds = ", ".join(f.witness.kind for f in res.failures)
            return "%s (%s engine)" % (kinds, res.by)
        return res.note
    if res.failures:
        nodes = [f.node for f in res.failures if f.node is not None]
        if res.id == "assumption-2":
            items = ["option %d / node %d" % (f.witness.option, f.node) for f in res.failures]
        else:
            items = [tree.describe(k) for k in dict.fromkeys(nodes)]
        more = " ... (%d in all)" % len(items) if len(items) > 4 else ""
        return (", ".join(items[:4]) + more) or "-"
    if res.undecided:
        return "undecided: %s" % ", ".join(str(x) for x in res.undecided[:8])
    return ""


def _where_initial(res) -> str:
    n = res.extra.get("initial_states")
    start = "%s initial state%s" % (format(n, ","), "" if n == 1 else "s") if n is not None else "the start"
    if res.status == Status.HOLDS:
        return "from %s: every run reaches S0, the longest in %d of %d ticks" % (start, res.longest, res.bound)
    if res.failures:
        return "%s from %s" % (res.failures[0].witness.kind, start)
    return res.note


def _initial_lines(report) -> list[str]:
    """The start (docs/spec.md section 6b): inside S0^AO or not, and the run."""
    res = report.checks["from-initial"]
    lines = ["initial (%s): %s" % (report.tree.model.initial_text or "-",
                                   "inside S0^AO, so Theorem 1 covers the start too"
                                   if res.extra.get("in_S0_AO") else
                                   "not inside S0^AO: Theorem 1 says nothing about this start")]
    run = res.extra.get("run")
    if run is not None:
        shown = " ".join(run[:3 * LIST_LIMIT]) + (" ... (%d in all; --json lists them)" % len(run)
                                                  if len(run) > 3 * LIST_LIMIT else "")
        which = "the longest run" if res.status == Status.HOLDS else "the counterexample run"
        lines.append("  %s completes %d action%s: %s" % (which, len(run), "" if len(run) == 1 else "s",
                                                      shown or "none"))
    plan = _plan_line(res)
    if plan:
        lines.append(plan)
    return lines


def _plan_line(res) -> str | None:
    """The run from :init as a plan, and pyperplan's (btmc.pddl.plans), e.g.
    ``the tree's plan: 8 steps, valid under PDDL semantics; pyperplan (astar, shortest): 6 steps``."""
    plan, other = res.extra.get("plan"), res.extra.get("planner")
    if plan is None and other is None:
        return None
    parts = []
    if plan is not None:
        parts.append("the tree's plan: %d step%s, %s" % (plan["length"], "" if plan["length"] == 1 else "s",
                                                         "valid under PDDL semantics" if plan["valid"]
                                                         else "NOT valid: " + plan["message"]))
    if other is not None:
        if other["status"] == "solved":
            parts.append("pyperplan (%s%s): %d step%s" % (other["search"], ", shortest" if other["optimal"] else "",
                                                         other["length"], "" if other["length"] == 1 else "s"))
        elif other["status"] == "unsolvable":
            parts.append("pyperplan: proved unsolvable")
        else:
            parts.append("pyperplan: %s" % (other.get("message") or "no answer"))
    return "  " + "; ".join(parts)


def _engine_lines(report) -> list[str]:
    """Which engine ran and why (``stats.engine_choice``, btmc.engines.bdd_cost)."""
    choice = report.stats.get("engine_choice")
    ran = report.stats.get("engine")
    if not choice or ran is None:
        return []
    line = "engine: %s (%s)" % (ran, choice["reason"])
    if ran == "guided" and choice["engine"] != "guided":
        line = ("engine: guided (a search from the failed premises' witnesses found the counterexample "
                "before the %s engine ran: %s)" % (choice["engine"], choice["reason"]))
    elif ran != choice["engine"]:
        line = "engine: %s (chosen: %s, %s; it gave no answer)" % (ran, choice["engine"], choice["reason"])
    out = [line]
    bdd = report.stats.get("bdd")
    if bdd and "peak_nodes" in bdd:
        out.append("  bdd: peak %s live nodes, %s fixpoint round(s), %s reordering(s)"
                   % (format(bdd["peak_nodes"], ","), bdd.get("rounds", "-"), bdd.get("reorderings", 0)))
    return out


def check_text(report) -> str:
    from .results import StepWitness
    from .premises.disturbances import NOT_REJECTED
    from .verdict import CHECK_IDS
    tree = report.tree
    m = tree.model
    source = getattr(tree, "source", None)
    lines = ["btmc check: %s (%s%s)" % (m.name, m.path, ", tree %s" % source.path if source and source.path != m.path
                                         else ""),
             "tree: %d nodes, %d action nodes, %d conditions; Theorem 1 bound sum tau = %d"
             % (len(tree), tree.action_count, len(m.conditions), tree.sum_tau), ""]
    rows = [[cid, report.checks[cid].status, _where(tree, report.checks[cid])] for cid in report.check_ids]
    lines.append(table(["check", "status", "where"], rows))
    lines.append("")
    dead = report.dead_nodes
    lines.append("dead action nodes (never selected in D): %s"
                 % (_listed([tree.describe(k) for k in dead]) if dead else "none"))
    if "from-initial" in report.checks:
        lines += _initial_lines(report)
    if report.disturbances:
        lines.append("disturbances: " + ", ".join("%s %s" % (k, v.status) for k, v in report.disturbances.items()))
    conv = report.convergence
    if conv is not None and conv.regions:
        r = conv.regions
        lines.append("regions: |D| = %d, |S0| = %d, |S0^AO| = %d, |ROA| = %d (S0^AO %s ROA)"
                     % (r.D, r.S0, r.S0_AO, r.roa, "within" if r.S0_AO_in_roa else "NOT within"))
        if conv.roa_examples:
            lines.append("  converging from outside S0^AO, e.g.: " +
                         "; ".join("{%s}" % ", ".join(s) for s in conv.roa_examples[:3]))
    elif conv is not None and conv.status == Status.UNKNOWN and report.checks["convergence"].by == "theorem-1":
        lines.append("regions: not computed (%s; --regions always computes them)"
                     % (conv.note or "%s engine: its budget ran out" % conv.engine))
    lines += _engine_lines(report)
    if getattr(report, "teleo", None):
        bad = [r.node for r in report.teleo if r.status == Status.FAILS]
        lines.append("teleo-reactive ([10], [11], flattened form): %s" % (
            "every action reaches a row to its left" if not bad else
            "%d of %d actions do not reach a row to their left (%s): that argument does not apply here"
            % (len(bad), len(report.teleo), _listed(["node %d" % k for k in bad]))))
    lines += not_backchained_lines(getattr(report, "not_backchained", []))
    notes = recursion_notes(tree)
    for note in notes[:LIST_LIMIT]:
        lines.append("note: " + note)
    if len(notes) > LIST_LIMIT:
        lines.append("note: ... %d literals in all stay conditions because an ancestor PPA achieves them "
                     "(--json: recursion)" % len(notes))
    failures = [(cid, f) for cid in report.check_ids for f in report.checks[cid].failures]
    if failures:
        lines.append("")
        lines.append("Why:")
        for cid, f in failures:
            lines.append("  [%s] %s" % (cid, f.message))
            w = f.witness
            if isinstance(w, StepWitness):
                lines.append("      state: {%s}" % ", ".join(w.state))
                if w.next is not None:
                    lines.append("      next:  {%s}" % ", ".join(w.next))
    bad = {k: v for k, v in report.disturbances.items() if v.status == NOT_REJECTED}
    if bad:
        lines.append("")
        lines.append("Disturbances the tree does not reject (beside the verdict; --fail-on-disturbance):")
    for k, v in bad.items():
        lines.append("  [%s] %s" % (k, v.message))
    lines.append("")
    if report.basis == "from-initial":
        region = _region_verdict(report, CHECK_IDS)
        lines.append("verdict: %s (from the initial states; region-wide, over S0^AO: %s)"
                     % (report.verdict.upper(), region.upper()))
    else:
        lines.append("verdict: %s" % report.verdict.upper())
    return "\n".join(lines) + "\n"


def _listed(items: list[str]) -> str:
    """At most LIST_LIMIT items, then how many there are."""
    shown = ", ".join(items[:LIST_LIMIT])
    return shown + (", ... (%d in all; --json lists them)" % len(items) if len(items) > LIST_LIMIT else "")


def _region_verdict(report, ids) -> str:
    statuses = [report.checks[c].status for c in ids]
    return "violated" if Status.FAILS in statuses else \
        "verified" if all(s == Status.HOLDS for s in statuses) else "unknown"


def not_backchained_lines(found: list[dict]) -> list[str]:
    """The "not backchained" findings (btmc.deviations) as text lines."""
    if not found:
        return []
    lines = ["not backchained (Algorithm 1 would not build this tree; every check above reads the "
             "tree as it is):"]
    for d in found[:LIST_LIMIT]:
        where = "node %d%s" % (d["node"], ", line %d" % d["line"] if "line" in d else "")
        lines.append("  %s (%s): %s" % (d["label"], where, d["reason"]))
    if len(found) > LIST_LIMIT:
        lines.append("  ... %d in all (--json: not_backchained)" % len(found))
    return lines


def trace_text(trace, tree: Tree) -> str:
    """A trace as ``btmc trace show`` prints it: per tick the selected action
    node, the counter, the step and what changed; for a lasso, where the cycle
    starts again."""
    from .semantics import compiled
    sem, names = compiled(tree), list(tree.model.conditions)
    rows, prev = [], None
    for i, st in enumerate(trace.steps):
        status, k = sem.select(st.state)
        if prev is None:
            what = "start: {%s}" % ", ".join(sem.true_conditions(st.state))
        else:
            what = " ".join(("+" if st.state >> b & 1 else "-") + c for b, c in enumerate(names)
                            if (prev ^ st.state) >> b & 1) or "(no change)"
        rows.append([i, tree.describe(k) if k is not None else status.upper(), st.counter, st.step or "-", what])
        prev = st.state
    text = table(["tick", "action", "counter", "step", "what changed"], rows)
    if trace.kind == RunKind.LASSO and trace.cycle_start is not None:
        text += ("\nthe step after tick %d returns to tick %d: the cycle repeats forever"
                 % (len(trace.steps) - 1, trace.cycle_start))
    return text
