"""The worlds a model can name in ``simulation: world:``.

A world is a module ``btmc/sim/worlds/<name>.py`` exposing

* ``REGISTRY`` -- a :class:`btmc.sim.world.Registry` of predicates,
  controllers and events (the only names a binding may use);
* ``LAYOUT`` -- ``{param: Param}``: the ``simulation: layout:`` keys;
* ``START_KEYS`` -- ``{key: help}``: what ``--start key=value`` accepts;
* ``make(layout) -> World``.

Adding a world is adding such a file: it is found by its module name, and
nothing outside :mod:`btmc.sim` changes (docs/simulation.md, "Adding a
world").
"""

from __future__ import annotations

import importlib
import pkgutil
import re

_NAME = re.compile(r"^[a-z_][a-z0-9_]*$")


def names() -> list[str]:
    """The worlds shipped in this package."""
    return sorted(m.name for m in pkgutil.iter_modules(__path__) if not m.name.startswith("_"))


def get(name: str):
    """The world module called ``name``; ``KeyError`` when there is none."""
    if not _NAME.match(name) or name not in names():
        raise KeyError(name)
    return importlib.import_module("%s.%s" % (__name__, name))
