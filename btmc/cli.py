"""The ``btmc`` command line (docs/cli.md).

Exit statuses: 0 verified / success, 1 violated (or: not reproduced, no
repair), 2 input or usage error, 3 unknown (nothing failed, something was not
decided: a timeout or a resource bound), 4 internal error (btmc contradicted
itself; always a bug).

Every command computes its whole output before writing any of it
(:mod:`btmc.output`), so an error never leaves half an output behind.
"""

from __future__ import annotations

import argparse
import importlib
import os
import signal
import sys

from . import inputs, interrupt, output
from .version import __version__
from .errors import EXIT_INTERNAL, EXIT_OK, EXIT_UNKNOWN, BtmcError, InternalError, ResourceLimit, UsageError

# Modules that add sub-commands: each has register(subparsers) and sets
# `func` on its parsers.  Heavy imports happen inside the commands.
COMMAND_MODULES = ("btmc.commands", "btmc.repair_commands", "btmc.sim.commands", "btmc.export.commands",
                   "btmc.pddl.commands", "btmc.report.commands", "btmc.batch_commands")


class _Parser(argparse.ArgumentParser):
    def error(self, message):                 # one line, exit 2, like every input error
        raise UsageError("%s: %s" % (self.prog, message))


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="btmc", description="Model checker for backward chained Behavior Trees "
                     "(Ogren, Convergence Analysis of Backward Chained BTs).")
    parser.add_argument("--version", action="version", version="btmc " + __version__)
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    for name in COMMAND_MODULES:
        try:
            module = importlib.import_module(name)
        except ModuleNotFoundError as exc:
            if exc.name and name.startswith(exc.name):   # a command family not present
                continue
            raise
        module.register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run one command; the exit status.  ``argv=None`` (the command line
    itself) owns the process: after a signal it exits at once, without the
    interpreter's teardown of a large run's objects (half a second on a
    12,000-node tree), so the process is gone within a second."""
    with interrupt.handling():           # SIGINT 130, SIGTERM 143, within a second (docs/cli.md)
        try:
            return _main(argv)
        except KeyboardInterrupt as exc:
            signum = getattr(exc, "signum", signal.SIGINT)
            interrupt.report(signum)
            if argv is None:
                interrupt.exit_now(128 + signum)
            return 128 + signum


def _main(argv: list[str] | None) -> int:
    try:
        args = build_parser().parse_args(argv)
        inputs.check_arguments(args)     # regular files only, '-' where documented
        output.begin(args)               # output targets: never an input, never a directory
        return int(args.func(args) or 0)
    except BtmcError as exc:             # input, usage, unknown (a bound) and internal errors
        print(_describe(exc), file=sys.stderr)
        return exc.exit_status
    except BrokenPipeError:
        return EXIT_OK
    except MemoryError:                  # an estimate missed (btmc.memory): still unknown, not a crash
        print("btmc: resource limit: out of memory; the answer is unknown (docs/cli.md, "
              "\"Resources\")", file=sys.stderr)
        return EXIT_UNKNOWN
    except Exception as exc:             # never a traceback for users; BTMC_DEBUG=1 shows it
        if os.environ.get("BTMC_DEBUG"):
            raise
        print("btmc: INTERNAL ERROR %s: %s (set BTMC_DEBUG=1 for a traceback)"
              % (type(exc).__name__, exc), file=sys.stderr)
        return EXIT_INTERNAL


def _describe(exc: BtmcError) -> str:
    if isinstance(exc, ResourceLimit):
        return "btmc: resource limit: %s" % exc
    if isinstance(exc, InternalError):
        return "btmc: INTERNAL ERROR (a bug in btmc, please report it with the model): %s" % exc
    return str(exc)


if __name__ == "__main__":
    sys.exit(main())
