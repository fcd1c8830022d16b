"""Compiled geometric routines that more than one engine uses (one copy each)."""

from __future__ import annotations

import numba


@numba.njit(inline="always", cache=True, error_model="numpy")
def clip_polygon(poly, nv, a0, a1, b, out):
    """Sutherland-Hodgman: the part of the convex polygon ``poly[:nv]`` with ``a0 x + a1 y ≤ b``,
    written into ``out``; returns its vertex count (0 when nothing is left). ``out`` must not be
    ``poly`` and holds at least ``nv + 1`` vertices."""
    m = 0
    for i in range(nv):
        k = i - 1 if i > 0 else nv - 1
        px, py = poly[k, 0], poly[k, 1]
        cx, cy = poly[i, 0], poly[i, 1]
        fp = a0 * px + a1 * py - b
        fc = a0 * cx + a1 * cy - b
        if fc <= 0.0:
            if fp > 0.0:
                s = fp / (fp - fc)
                out[m, 0], out[m, 1] = px + s * (cx - px), py + s * (cy - py)
                m += 1
            out[m, 0], out[m, 1] = cx, cy
            m += 1
        elif fp <= 0.0:
            s = fp / (fp - fc)
            out[m, 0], out[m, 1] = px + s * (cx - px), py + s * (cy - py)
            m += 1
    return m


__all__ = ["clip_polygon"]
