"""Whether the compiled kernels are in numba's cache, so that a command can say it compiles them.

numba compiles each kernel on its first call and keeps the machine code (``cache=True``) beside
the sources; a fresh install, a new Python or an edited kernel compiles again (about 10 s on a
2-core machine). `needs_compiling` tells, before the call, whether that will happen.
"""

from __future__ import annotations

from importlib import import_module

_KERNELS = {
    "planar": ("mcdpr.engine.planar", ("_margins_kernel",)),
    "general": ("mcdpr.engine.general", ("_status_kernel",)),
    "general_margins": ("mcdpr.engine.general", ("_margins_kernel",)),
}


def needs_compiling(engine: str) -> bool:
    """True when the kernel of ``engine`` has no valid cached machine code.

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
