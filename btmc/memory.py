"""Memory before allocation (docs/cli.md, "Resources").

An engine that allocates by the size of the state space first estimates
what it will need and calls :func:`require`.  Past what the machine has it
stops with :class:`~btmc.errors.ResourceLimit` (exit 3: the answer is
unknown), naming the size it would need and the option that helps -- never a
``MemoryError``, never a machine that swaps.

What the machine has (:func:`available`) is the least of: the memory Linux
can give without swapping (``MemAvailable`` in ``/proc/meminfo``, or psutil
where there is no ``/proc``), the cgroup's limit less its use, and the
address-space and data limits (``ulimit -v``, ``ulimit -d``) less what the
process holds; btmc plans to use at most :data:`FRACTION` of it.
``BTMC_MAX_MEMORY`` (bytes, or with a ``K``/``M``/``G``/``T`` suffix) lowers
it further.
"""

from __future__ import annotations

import os
import re

from .errors import ResourceLimit

FRACTION = 0.8
_UNITS = {"": 1, "K": 1 << 10, "M": 1 << 20, "G": 1 << 30, "T": 1 << 40}


def human(nbytes: float) -> str:
    """``32 TiB``, ``1.5 GiB``, ``120 MiB``."""
    n = float(nbytes)
    for unit in ("B", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"):
        if n < 1024 or unit == "EiB":
            return ("%d %s" % (n, unit)) if unit == "B" or n >= 100 else ("%.1f %s" % (n, unit))
        n /= 1024
    return "%d B" % nbytes


def parse_size(text: str) -> int | None:
    """``"512M"`` -> 536870912; None when ``text`` is not a size."""
    m = re.fullmatch(r"\s*([0-9]+(?:\.[0-9]+)?)\s*([KMGT]?)(?:i?B)?\s*", str(text), re.IGNORECASE)
    if m is None:
        return None
    return int(float(m.group(1)) * _UNITS[m.group(2).upper()])


def _proc_kb(path: str, key: str) -> int | None:
    """The ``key:`` line of a /proc file (in kB there), in bytes; None when absent."""
    try:
        with open(path, encoding="ascii") as fh:
            for line in fh:
                if line.startswith(key + ":"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    return None


def _meminfo() -> int | None:
    available = _proc_kb("/proc/meminfo", "MemAvailable")
    if available is not None:
        return available
    try:
        import psutil
        return int(psutil.virtual_memory().available)
    except Exception:                              # no psutil, or it cannot tell
        return None


def _cgroup() -> int | None:
    for limit_file, usage_file in (("/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory.current"),
                                   ("/sys/fs/cgroup/memory/memory.limit_in_bytes",
                                    "/sys/fs/cgroup/memory/memory.usage_in_bytes")):
        try:
            with open(limit_file, encoding="ascii") as fh:
                limit = fh.read().strip()
            with open(usage_file, encoding="ascii") as fh:
                usage = int(fh.read().strip())
        except (OSError, ValueError):
            continue
        if limit.isdigit() and int(limit) < 1 << 60:
            return max(0, int(limit) - usage)
    return None


def _rlimits() -> list[int]:
    try:
        import resource
    except ImportError:
        return []
    held = _vm_size()
    out = []
    for name in ("RLIMIT_AS", "RLIMIT_DATA"):
        which = getattr(resource, name, None)
        if which is None:
            continue
        soft, _ = resource.getrlimit(which)
        if soft != resource.RLIM_INFINITY and soft > 0:
            out.append(max(0, soft - held))
    return out


def _vm_size() -> int:
    return _proc_kb("/proc/self/status", "VmSize") or 0


def available() -> int | None:
    """Bytes btmc may still allocate (module docstring), or None when the
    machine does not say."""
    candidates = [c for c in [_meminfo(), _cgroup(), *_rlimits()] if c is not None]
    env = parse_size(os.environ.get("BTMC_MAX_MEMORY", "") or "x")
    if env is not None:
        candidates.append(env)
    return min(candidates) if candidates else None


def require(nbytes: int, what: str, helps: str) -> None:
    """Raise :class:`ResourceLimit` when ``what`` would need more than
    :data:`FRACTION` of :func:`available` memory; ``helps`` names the option
    that avoids it."""
    have = available()
    if have is None:
        return
    if nbytes > have * FRACTION:
        raise ResourceLimit("%s would need about %s of memory, and %s is available; %s"
                            % (what, human(nbytes), human(have), helps))
