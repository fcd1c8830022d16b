"""What the engines keep between calls: per-robot constants, and numba's cache of the kernels.

- `per_robot`: what an engine derives from a robot alone (tension limits, base rows, required
  wrenches, tolerances, index tables), packed once per robot object. A `Robot` is immutable (frozen
  dataclass, read-only arrays), so it can be kept as long as the robot lives. Robots hold numpy
  arrays and are not hashable: the cache is keyed by the object's identity and an entry goes when
  its robot is collected.
- `needs_compiling`: whether the compiled kernels are in numba's cache, so that a command can say
  it compiles them. numba compiles each kernel on its first call and keeps the machine code
  (``cache=True``) beside the sources; a fresh install, a new Python or an edited kernel compiles
  again (about 10 s on a 2-core machine).
"""

from __future__ import annotations

import weakref
from importlib import import_module

_CACHE: dict[tuple[int, str], tuple[weakref.ref, object]] = {}


def per_robot(robot, name: str, build):
    """``build(robot)``, computed once per robot object and ``name``, then returned from the cache."""
    key = (id(robot), name)
    hit = _CACHE.get(key)
    if hit is not None and hit[0]() is robot:
        return hit[1]
    value = build(robot)
    _CACHE[key] = (weakref.ref(robot, lambda _, key=key: _CACHE.pop(key, None)), value)
    return value


# The entry points of each engine: the parallel kernel and the serial one of small batches.
_KERNELS = {
    "planar": ("mcdpr.engine.planar", ("_margins_kernel", "_margins_block")),
    "general": ("mcdpr.engine.general", ("_status_kernel",)),
    "general_margins": ("mcdpr.engine.general", ("_margins_kernel", "_margins_range")),
}


def needs_compiling(engine: str) -> bool:
    """True when a kernel of ``engine`` has no valid cached machine code.

    ``engine``: ``"planar"`` (margins of planar point-mass robots), ``"general"`` (the classes of
    every other kind, as maps use) or ``"general_margins"`` (their margins, as `evaluate` uses).

    Reads numba's cache index (its source stamp must match the source); when the cache cannot be
    inspected (another numba version, caching disabled) the answer is False: say nothing rather
    than something wrong.
    """
    module_name, names = _KERNELS[engine]
    module = import_module(module_name)
    for name in names:
        try:
            cache_file = getattr(module, name)._cache._cache_file
            if not cache_file._load_index():
                return True
        except Exception:  # noqa: BLE001 - numba internals: never fail a command over a message
            return False
    return False


__all__ = ["needs_compiling", "per_robot"]
