"""The figures of the discovery loop's reports (:mod:`.report`).

Each ``plot_*`` writes one PNG from the plain data of a diagnosis or a
comparison (their ``as_dict()``) and returns the figure
(:func:`~landlab_dipm.plotting.save_figure`): the signals and candidates as
bars, the accuracy ladder, the error maps side by side and the accuracy per
failure.
"""

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.colors import ListedColormap, to_rgba
from matplotlib.figure import Figure
from matplotlib.patches import Patch

from ..plotting import hillshade, save_figure
from ..scoring import ERROR_CLASSES

__all__ = [
    "plot_signals",
    "plot_candidates",
    "plot_ladder",
    "plot_error_maps",
    "plot_per_failure",
]


def _fig(size):
    fig = Figure(figsize=size, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def _hbars(path, labels, values, colours, *, row_height, empty, lines, xlabel, title):
    """Horizontal bars, one a row from the bottom, dashed lines at ``lines``
    and a solid one at 0; the ``empty`` text alone when there is no row."""
    fig = _fig((8.0, row_height * max(len(values), 3) + 1.2))
    ax = fig.add_subplot()
    if not values:
        ax.text(0.5, 0.5, empty, ha="center", va="center")
        ax.set_axis_off()
        return save_figure(fig, path)
    ax.barh(range(len(values)), values, color=colours)
    ax.set_yticks(range(len(values)), labels, fontsize=8)
    for x in lines:
        ax.axvline(x, color="k", lw=0.8, ls="--")
    ax.axvline(0, color="k", lw=0.5)
    ax.set_xlabel(xlabel)
    ax.set_title(title)
    return save_figure(fig, path)


def plot_signals(path, signals, *, top=16):
    """Horizontal bars of the strongest signals (strength 1 = strong threshold)."""
    rows = signals[:top][::-1]
    return _hbars(
        path,
        [_signal_label(s) for s in rows],
        [np.sign(s["effect_size"]) * s["strength"] for s in rows],
        ["#d7191c" if s["strong"] else "#999999" for s in rows],
        row_height=0.35,
        empty="no signal could be computed",
        lines=(-1, 1),
        xlabel="signed strength (effect size over the strong-signal threshold and "
        "over twice the null)",
        title="covariate signals (red: strong)",
    )


def _signal_label(s):
    stat = s["statistic"]
    if stat == "spearman_runout":
        return f"{s['trait']} ~ runout error"[:70]
    extra = f" [class {s['class']}]" if "class" in s else ""
    return f"{s['covariate']} ({s.get('source', '')}): {stat}{extra}"


def plot_candidates(path, candidates, *, threshold=2.0):
    """Bars of the cross-validated gain of every candidate."""
    rows = candidates[::-1]
    cv = all(r.get("cv_gain") is not None for r in rows)
    return _hbars(
        path,
        [r["label"] for r in rows],
        [
            r["cv_gain"]
            if r.get("cv_gain") is not None
            else (r["in_sample_gain"] or 0.0)
            for r in rows
        ],
        ["#1a9641" if r["significant"] else "#bbbbbb" for r in rows],
        row_height=0.4,
        empty="no candidate",
        lines=(threshold,),
        xlabel="cross-validated accuracy gain over the baseline (points)"
        if cv
        else "in-sample accuracy gain (points; no cross-validation possible)",
        title="candidate effects (green: significant)",
    )


def plot_ladder(path, ladder):
    """Bars of the accuracy ladder of a comparison."""
    fig = _fig((7.5, 3.8))
    ax = fig.add_subplot()
    acc = [r["accuracy_index"] or 0.0 for r in ladder]
    colours = ["#bbbbbb", "#2b83ba", "#fdae61", "#1a9641"][: len(ladder)]
    ax.bar(range(len(ladder)), acc, color=colours)
    for i, a in enumerate(acc):
        ax.text(i, a + 0.5, f"{a:.1f}", ha="center", va="bottom", fontsize=9)
    ax.set_xticks(
        range(len(ladder)), [r["step"] for r in ladder], fontsize=8, rotation=12
    )
    ax.set_ylabel("accuracy index (%)")
    ax.set_ylim(0, min(100, max(acc) * 1.15 + 5))
    ax.set_title("accuracy ladder")
    return save_figure(fig, path)


def _draw_classes(ax, classes, elevation, geo, title):
    shape = geo.shape
    extent = (
        geo.x0 - geo.dx / 2,
        geo.x0 + (shape[1] - 0.5) * geo.dx,
        geo.y0 - geo.dx / 2,
        geo.y0 + (shape[0] - 0.5) * geo.dx,
    )
    shade = hillshade(elevation, shape, geo.dx)
    grey = ListedColormap(np.linspace(0.55, 1.0, 256)[:, None].repeat(3, axis=1))
    ax.imshow(
        np.ma.masked_invalid(shade),
        cmap=grey,
        origin="lower",
        extent=extent,
        vmin=0,
        vmax=1,
        interpolation="nearest",
    )
    codes = sorted(ERROR_CLASSES)
    img = np.asarray(classes).reshape(shape).astype(int)
    cmap = ListedColormap([to_rgba(ERROR_CLASSES[k][1]) for k in codes])
    img = np.ma.masked_where((img == 0) | (img == 4), img)
    ax.imshow(
        img,
        cmap=cmap,
        vmin=0.5,
        vmax=4.5,
        origin="lower",
        extent=extent,
        alpha=0.8,
        interpolation="nearest",
    )
    ax.set_aspect("equal")
    ax.set_title(title, fontsize=10)
    ax.ticklabel_format(useOffset=False, style="plain")
    ax.tick_params(labelsize=7)


def plot_error_maps(path, maps, elevation, geo, titles):
    """Error classes of several runs side by side (TN left clear)."""
    fig = _fig((5.5 * len(maps), 5.2))
    axes = fig.subplots(1, len(maps), squeeze=False)[0]
    for ax, emap, title in zip(axes, maps, titles, strict=True):
        _draw_classes(ax, emap.classes, elevation, geo, title)
    handles = [
        Patch(facecolor=ERROR_CLASSES[k][1], label=ERROR_CLASSES[k][0])
        for k in (1, 2, 3)
    ]
    axes[-1].legend(handles=handles, loc="lower right", fontsize=8)
    return save_figure(fig, path)


def plot_per_failure(path, rows):
    """Per-failure accuracy, baseline against extended model."""
    fig = _fig((5.0, 5.0))
    ax = fig.add_subplot()
    a = np.array([r["baseline_accuracy"] for r in rows], float)
    b = np.array(
        [
            r["extended_accuracy"] if r["extended_accuracy"] is not None else np.nan
            for r in rows
        ],
        float,
    )
    ok = np.isfinite(a) & np.isfinite(b)
    up = ok & (b > a + 0.5)
    down = ok & (b < a - 0.5)
    same = ok & ~up & ~down
    ax.scatter(a[up], b[up], c="#1a9641", s=18, label=f"better ({up.sum()})")
    ax.scatter(a[down], b[down], c="#d7191c", s=18, label=f"worse ({down.sum()})")
    ax.scatter(a[same], b[same], c="#777777", s=18, label=f"within 0.5 ({same.sum()})")
    ax.plot([0, 100], [0, 100], "k--", lw=0.8)
    ax.set_xlim(0, 100)
    ax.set_ylim(0, 100)
    ax.set_aspect("equal")
    ax.set_xlabel("baseline accuracy of the failure (%)")
    ax.set_ylabel("extended accuracy of the failure (%)")
    ax.legend(fontsize=8, loc="lower right")
    ax.set_title("per-failure change")
    return save_figure(fig, path)
