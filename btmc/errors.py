"""The errors btmc reports to users (exit statuses in docs/cli.md)."""

from __future__ import annotations


class InputError(Exception):
    """Bad input: printed as one line ``FILE:LINE: key 'KEY': message``, exit 2."""

    def __init__(self, path: str, line: int, key: str, message: str):
        super().__init__(message)
        self.path, self.line, self.key, self.message = path, line, key, message

    def __str__(self) -> str:
        return "%s:%d: key '%s': %s" % (self.path, self.line, self.key, self.message)


class InternalError(Exception):
    """A disagreement btmc must never hide (e.g. Theorem 1 contradicted, a
    counterexample that does not replay): exit 4."""


class ResourceLimit(Exception):
    """A resource bound was hit (``--max-nodes``, ``--time-budget``)."""
