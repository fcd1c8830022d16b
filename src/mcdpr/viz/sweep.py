"""Pictures of a design sweep (`mcdpr.analysis.sweep`): a metric over two varied fields, a
scatter matrix or parallel coordinates for more, and the Pareto front of two metrics.

Functions take the columns of a sweep's output (`mcdpr.analysis.sweep.read_sweep_table`: arrays
by name, NaN for impossible designs), draw on ``ax=None`` or a new figure, and return the artists
or the figure. matplotlib is imported inside them.
"""

from __future__ import annotations

import numpy as np

from mcdpr.viz.plots import plain_text

_UNITS = {"area": "m²", "volume": "m³", "fraction": "fraction of the map"}


def metric_label(name: str) -> str:
    """``feasible_area`` -> ``"feasible area (m²)"``; ``task_min_margin`` -> ``"... (N)"``; other
    names as written (`mcdpr.viz.plots.plain_text`: a ``$`` in a column name is no mathtext)."""
    if name == "task_min_margin":
        return "smallest margin of A_2 over the task (N)"
    if name == "task_feasible_fraction":
        return "feasible fraction of the task"
    head, _, kind = name.rpartition("_")
    if kind in _UNITS:
        return plain_text(f"{head} {kind} ({_UNITS[kind]})")
    return plain_text(name)


def _finite_limits(values: np.ndarray) -> tuple[float, float]:
    finite = values[np.isfinite(values)]
    if not len(finite):
        return 0.0, 1.0
    lo, hi = float(finite.min()), float(finite.max())
    return (lo, hi) if hi > lo else (lo - 0.5, hi + 0.5)


def _colour_scale(values):
    import matplotlib as mpl

    lo, hi = _finite_limits(np.asarray(values, float))
    return mpl.colors.Normalize(lo, hi), mpl.colormaps["viridis"]


def plot_metric_map(table, metric: str, x: str, y: str, *, reduce: str = "max", ax=None):
    """``metric`` over the varied fields ``x`` and ``y``.

    A grid of ``x`` and ``y`` values is drawn as coloured cells, reduced by ``reduce`` (max, min or
    mean) over the designs that share a cell (the other varied fields); a sample as a scatter.
    Impossible designs (NaN) are grey. Returns ``(artist, note)``, note saying what was reduced.
    """
    import matplotlib.pyplot as plt

    ax = ax or plt.gca()
    xv, yv, mv = (np.asarray(table[k], float) for k in (x, y, metric))
    ux, uy = np.unique(xv), np.unique(yv)
    norm, cmap = _colour_scale(mv)
    note = ""
    if len(ux) * len(uy) <= len(xv):
        grid = np.full((len(uy), len(ux)), np.nan)
        ix, iy = np.searchsorted(ux, xv), np.searchsorted(uy, yv)
        per_cell = np.zeros_like(grid)
        for i, j, value in zip(iy, ix, mv, strict=True):
            per_cell[i, j] += 1
            if np.isnan(value):
                continue
            old = grid[i, j]
            if np.isnan(old):
                grid[i, j] = value
            elif reduce == "max":
                grid[i, j] = max(old, value)
            elif reduce == "min":
                grid[i, j] = min(old, value)
            else:
                grid[i, j] = old + value
        if reduce == "mean":
            valid = np.zeros_like(grid)
            np.add.at(valid, (iy, ix), ~np.isnan(mv))
            grid = np.where(valid > 0, grid / np.maximum(valid, 1), np.nan)
        if per_cell.max() > 1:
            note = f"{reduce} over the {int(per_cell.max())} designs of each cell (the other varied fields)"
        edges = [_edges(u) for u in (ux, uy)]
        norm, _ = _colour_scale(grid)  # the colours span the values drawn
        ax.set_facecolor("0.85")
        artist = ax.pcolormesh(*edges, np.ma.masked_invalid(grid), cmap=cmap, norm=norm, shading="flat")
    else:
        bad = np.isnan(mv)
        artist = ax.scatter(xv[~bad], yv[~bad], c=mv[~bad], cmap=cmap, norm=norm, s=14, edgecolors="none")
        if bad.any():
            ax.scatter(xv[bad], yv[bad], c="0.6", marker="x", s=14, label="impossible design")
            ax.legend(loc="best", fontsize=8)
    ax.set_xlabel(plain_text(x))
    ax.set_ylabel(plain_text(y))
    return artist, note


def _edges(u: np.ndarray) -> np.ndarray:
    if len(u) == 1:
        return np.array([u[0] - 0.5, u[0] + 0.5])
    mid = (u[1:] + u[:-1]) / 2
    return np.concatenate([[2 * u[0] - mid[0]], mid, [2 * u[-1] - mid[-1]]])


def plot_scatter_matrix(table, metric: str, fields: list[str], *, fig=None):
    """A matrix of scatter plots of every pair of ``fields``, coloured by ``metric`` (where designs
    overlap, the best shows); on the shaded diagonal, the metric against each field. Returns the
    figure."""
    import matplotlib.pyplot as plt

    k = len(fields)
    fig = fig or plt.figure(figsize=(2.5 * k + 1.6, 2.3 * k + 0.8), layout="constrained")
    axes = fig.subplots(k, k, squeeze=False)
    mv = np.asarray(table[metric], float)
    norm, cmap = _colour_scale(mv)
    ok = ~np.isnan(mv)
    size = 12 if len(mv) <= 2000 else 3
    artist = None
    for i, fy in enumerate(fields):
        for j, fx in enumerate(fields):
            ax = axes[i, j]
            xv = np.asarray(table[fx], float)
            if i == j:
                ax.scatter(xv[ok], mv[ok], c=mv[ok], cmap=cmap, norm=norm, s=size, edgecolors="none")
                ax.set_ylabel(plain_text(f"{fy}\n({metric})" if j == 0 else metric), fontsize=8)
                ax.set_facecolor("0.95")
            else:
                yv = np.asarray(table[fy], float)
                best_last = np.argsort(mv[ok])  # where designs overlap, the best one shows
                xo, yo, mo = xv[ok][best_last], yv[ok][best_last], mv[ok][best_last]
                artist = ax.scatter(xo, yo, c=mo, cmap=cmap, norm=norm, s=size, edgecolors="none")
                if (~ok).any():
                    ax.scatter(xv[~ok], yv[~ok], c="0.6", marker="x", s=size)
                ax.set_ylabel(plain_text(fy) if j == 0 else "", fontsize=8)
            ax.set_xlabel(plain_text(fx) if i == k - 1 else "", fontsize=8)
            ax.tick_params(labelsize=7)
    if artist is None:  # one field: the diagonal only
        artist = axes[0, 0].collections[0]
    fig.colorbar(artist, ax=axes, label=metric_label(metric), shrink=0.8)
    fig.get_layout_engine().set(w_pad=0.04, h_pad=0.04)
    return fig


def plot_parallel_coordinates(table, metric: str, fields: list[str], *, ax=None):
    """One polyline per design across an axis per varied field and one for ``metric`` (each
    scaled to its own range, labelled with its minimum and maximum), coloured by ``metric``.
    Impossible designs are not drawn. Returns the line collection."""
    import matplotlib.pyplot as plt
    from matplotlib.collections import LineCollection

    ax = ax or plt.gca()
    columns = [*fields, metric]
    mv = np.asarray(table[metric], float)
    ok = np.isfinite(mv)
    data = np.column_stack([np.asarray(table[c], float)[ok] for c in columns])
    limits = [_finite_limits(data[:, k]) for k in range(len(columns))]
    scaled = np.column_stack([(data[:, k] - lo) / (hi - lo) for k, (lo, hi) in enumerate(limits)])
    xs = np.arange(len(columns))
    norm, cmap = _colour_scale(mv)
    order = np.argsort(data[:, -1])  # best designs drawn last, on top
    lines = LineCollection(
        [np.column_stack([xs, row]) for row in scaled[order]],
        colors=cmap(norm(data[order, -1])),
        linewidths=0.8,
        alpha=0.6 if len(order) < 500 else 0.25,
    )
    ax.add_collection(lines)
    for k, (lo, hi) in enumerate(limits):
        ax.axvline(k, color="0.3", lw=0.8)
        ax.text(k, -0.04, f"{lo:.4g}", ha="center", va="top", fontsize=8)
        ax.text(k, 1.04, f"{hi:.4g}", ha="center", va="bottom", fontsize=8)
    ax.set_xlim(-0.3, len(columns) - 0.7)
    ax.set_ylim(-0.12, 1.12)
    ax.set_xticks(xs, [plain_text(c) for c in columns], rotation=15, ha="right", fontsize=8)
    ax.set_yticks([])
    for side in ("left", "right", "top"):
        ax.spines[side].set_visible(False)
    lines.set_array(None)
    return lines


def plot_pareto(table, a: str, b: str, front: np.ndarray, *, sense=(True, True), ax=None):
    """Every design in metrics ``a`` and ``b`` (grey), the Pareto front (red, joined in order of
    ``a``). Returns the front's line."""
    import matplotlib.pyplot as plt

    ax = ax or plt.gca()
    av, bv = np.asarray(table[a], float), np.asarray(table[b], float)
    ok = np.isfinite(av) & np.isfinite(bv)
    ax.scatter(av[ok], bv[ok], s=10, c="0.6", edgecolors="none", label=f"designs ({int(ok.sum())})")
    (line,) = ax.plot(av[front], bv[front], "o-", color="tab:red", ms=4, lw=1.2, label=f"Pareto front ({len(front)})")
    word = {True: "maximised", False: "minimised"}
    ax.set_xlabel(f"{metric_label(a)}, {word[sense[0]]}")
    ax.set_ylabel(f"{metric_label(b)}, {word[sense[1]]}")
    ax.legend(loc="best", fontsize=8)
    ax.grid(alpha=0.3)
    return line


def plot_sweep_figure(table, view: str, **options):
    """A new figure of one view of a sweep: ``"map"`` (options ``metric, x, y, reduce``),
    ``"matrix"`` or ``"parallel"`` (``metric, fields``), ``"pareto"`` (``metrics, front, sense``)."""
    import matplotlib.pyplot as plt

    n = len(table["design"])
    impossible = int(np.count_nonzero(table["reason"] != ""))
    tail = f"{n:,} designs" + (f", {impossible:,} impossible" if impossible else "")
    if view == "matrix":
        fig = plot_scatter_matrix(table, options["metric"], options["fields"])
        fig.suptitle(f"{metric_label(options['metric'])} over the varied fields: {tail}", fontsize=10)
        return fig
    if view == "parallel":
        fig, ax = plt.subplots(figsize=(max(6.0, 1.8 * (len(options["fields"]) + 1)), 4.2))
        lines = plot_parallel_coordinates(table, options["metric"], options["fields"], ax=ax)
        norm, cmap = _colour_scale(table[options["metric"]])
        fig.colorbar(plt.cm.ScalarMappable(norm=norm, cmap=cmap), ax=ax, label=metric_label(options["metric"]))
        hidden = " (not drawn)" if impossible else ""
        ax.set_title(f"{metric_label(options['metric'])} by design: {tail}{hidden}", fontsize=10)
        del lines
        fig.tight_layout()
        return fig
    fig, ax = plt.subplots(figsize=(6.4, 4.8))
    if view == "pareto":
        a, b = options["metrics"]
        plot_pareto(table, a, b, options["front"], sense=options.get("sense", (True, True)), ax=ax)
        ax.set_title(plain_text(f"Pareto front of {a} and {b}: {tail}"), fontsize=10)
    else:
        artist, note = plot_metric_map(
            table, options["metric"], options["x"], options["y"], reduce=options.get("reduce", "max"), ax=ax
        )
        fig.colorbar(artist, ax=ax, label=metric_label(options["metric"]))
        title = plain_text(f"{options['metric']}: {tail}")
        if impossible:
            title += " (grey)"
        ax.set_title(title + (f"\n{note}" if note else ""), fontsize=10)
    fig.tight_layout()
    return fig
