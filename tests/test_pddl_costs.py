"""What the import tolerates (btmc/pddl/lenient.py, docs/pddl.md "Action
costs" and "Tolerated"): the IPC files of the optimal tracks load unedited,
their costs ignored; numeric fluents that are not costs keep their one-line
error; equality without :equality passes; lines stay right."""

from __future__ import annotations

import os

import pytest

pytest.importorskip("pddl")

from btmc.cli import main                                     # noqa: E402
from btmc.pddl import load_pddl                                # noqa: E402
from btmc.pddl.lenient import without_costs                     # noqa: E402

FIX = os.path.join(os.path.dirname(os.path.abspath(__file__)), "fixtures", "pddl")
COSTED = [("elevators", "p01.pddl"), ("floortile", "opt-p01-001.pddl")]


def _files(domain: str, problem: str) -> tuple[str, str]:
    return os.path.join(FIX, domain, "domain.pddl"), os.path.join(FIX, domain, problem)


def _strip_costs_by_hand(text: str) -> str:
    """The same domain written without costs, as a reference (line-based: these
    files put each cost construct on lines of its own or at a line's end)."""
    import re
    text = re.sub(r"\(:functions[^;]*?\)\s*(-\s*number)?\s*\)", "", text, flags=re.S)
    text = re.sub(r"\(increase \(total-cost\) (\([^()]*\)|\d+)\)", "", text)
    return text.replace(":action-costs", "")


@pytest.mark.parametrize("domain,problem", COSTED)
def test_ipc_files_with_action_costs_load_as_without(domain, problem, tmp_path):
    d, p = _files(domain, problem)
    costed = load_pddl(d, p)
    with open(d) as fh:
        bare_domain = tmp_path / "domain.pddl"
        bare_domain.write_text(_strip_costs_by_hand(fh.read()))
    with open(p) as fh:
        import re
        text = re.sub(r"\(:metric[^()]*\([^()]*\)\s*\)", "", fh.read())
        text = re.sub(r"\(=\s*\([^()]*\)\s*\d+\)", "", text)
        bare_problem = tmp_path / "problem.pddl"
        bare_problem.write_text(text)
    bare = load_pddl(str(bare_domain), str(bare_problem))
    assert list(costed.conditions) == list(bare.conditions)
    assert [(a.id, a.pre, a.post, a.effects) for a in costed.actions] == \
        [(a.id, a.pre, a.post, a.effects) for a in bare.actions]
    assert len(costed.actions) > 100


def test_blanking_keeps_lines_and_columns():
    text = "(define (domain d)\n (:requirements :strips :action-costs)\n (:functions (total-cost) - number)\n" \
           " (:predicates (p) (q))\n (:action a :parameters () :precondition (p)\n" \
           "  :effect (and (q) (increase (total-cost) 3))))\n"
    out, blanked = without_costs(text)
    assert blanked and len(out) == len(text) and out.count("\n") == text.count("\n")
    assert "total-cost" not in out and ":action-costs" not in out and "(q)" in out
    assert [line.rstrip() for line in out.splitlines()][4] == text.splitlines()[4]


def test_numeric_fluents_that_are_not_costs_keep_their_error(tmp_path, capsys):
    d, p = _files("elevators", "p01.pddl")
    with open(d) as fh:
        text = fh.read().replace("(lift-at ?lift ?f2) (not (lift-at ?lift ?f1))",
                                 "(lift-at ?lift ?f2) (not (lift-at ?lift ?f1)) (decrease (fuel ?lift) 1)", 1)
    fuel = tmp_path / "domain.pddl"
    fuel.write_text(text)
    assert without_costs(text.lower()) == (text.lower(), False)
    assert main(["tree", "--pddl", str(fuel), p]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(str(fuel) + ":") and "numeric" in err[0]


def test_the_planner_reads_the_costed_files_too():
    pytest.importorskip("pyperplan")
    from btmc.pddl.planner import solve
    r = solve(*_files("floortile", "opt-p01-001.pddl"), time_limit=120, search="gbfs")
    assert r.status == "solved" and r.plan, r.message


def test_equality_without_the_requirement():
    """IPC 2018 snake uses (= ...) without :equality: the requirement is added,
    on the same line."""
    from btmc.pddl.lenient import lenient
    text = ("(define (domain d)\n (:requirements :strips :typing)\n (:types robot cell)\n"
            " (:predicates (at ?r - robot ?c - cell))\n"
            " (:action go :parameters (?r - robot ?a - cell ?b - cell)\n"
            "  :precondition (and (at ?r ?a) (not (= ?a ?b))) :effect (and (at ?r ?b) (not (at ?r ?a)))))\n")
    out = lenient(text)
    assert out.count("\n") == text.count("\n")
    assert out.splitlines()[1].split() == ["(:requirements", ":equality", ":strips", ":typing)"]
    assert lenient(out) == out                                  # nothing more to do
