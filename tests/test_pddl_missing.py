"""Without the optional ``pddl`` package: ``btmc import pddl`` is one line, exit 2.

Runs whether or not ``pddl`` is installed (the import is blocked here)."""

from __future__ import annotations

import os
import sys

from btmc.cli import main

BW = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "models", "pddl", "blocksworld")


def test_missing_pddl_package(monkeypatch, capsys):
    for name in list(sys.modules):
        if name == "pddl" or name.startswith("pddl."):
            monkeypatch.delitem(sys.modules, name)
    monkeypatch.setitem(sys.modules, "pddl", None)           # import pddl -> ImportError
    status = main(["import", "pddl", os.path.join(BW, "domain.pddl"),
                   os.path.join(BW, "problem-2blocks.pddl")])
    assert status == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    assert captured.err.count("\n") == 1
    assert captured.err.startswith("btmc: importing PDDL needs the optional 'pddl' package")
    assert "pip install 'btmc[pddl]'" in captured.err


def test_help_works_without_pddl(monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "pddl", None)
    try:
        main(["import", "pddl", "--help"])
    except SystemExit as exc:
        assert exc.code == 0
    assert "--mutex" in capsys.readouterr().out
