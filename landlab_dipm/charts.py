"""Charts of the package: the pair interaction (Fig. 2) and sweep heat maps.

Saved like every figure (:mod:`landlab_dipm.figures`); importable from
:mod:`landlab_dipm.plotting` too.
"""

import numpy as np

from landlab_dipm.figures import _new_figure, save_figure

__all__ = ["plot_interaction_curve", "plot_heatmap"]

#: Colour of the pair model's curve (the maps' inundation colour).
PAIR_COLOUR = "#ff7f0e"
#: Heat maps of at most this many cells carry their values.
MAX_ANNOTATED_CELLS = 150


def plot_interaction_curve(path, d_ratio, pair_total, theory):
    """Total pair-model interaction against the theory of eq. (2) (Fig. 2).

    Parameters
    ----------
    path : str or path-like
        Output file.
    d_ratio : array_like of float
        Particle spacing over initial spacing, ``d / d0``.
    pair_total : array_like of float
        Total non-dimensional force of the pair model (eq. 3 summed over the
        neighbours), ``f / (K0 h0 / d0)``.
    theory : array_like of float
        Eq. (2) at the same spacings, ``(1/3) (d0/d)**3``.

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> import pathlib, tempfile
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     fig = plot_interaction_curve(pathlib.Path(tmp) / "f.png", [1.0, 2.0],
    ...                                  [0.35, 0.05], [1 / 3, 1 / 24])
    >>> len(fig.axes[0].get_lines())
    2
    """
    d_ratio = np.asarray(d_ratio, dtype=float)
    pair_total = np.asarray(pair_total, dtype=float)
    theory = np.asarray(theory, dtype=float)
    if not d_ratio.shape == pair_total.shape == theory.shape or d_ratio.ndim != 1:
        raise ValueError(
            "d_ratio, pair_total and theory must be 1-D of one length, got "
            f"{d_ratio.shape}, {pair_total.shape}, {theory.shape}"
        )
    fig = _new_figure((5.5, 4.0))
    ax = fig.add_subplot()
    ax.plot(d_ratio, theory, color="black", label="theory, eq. (2)")
    ax.plot(
        d_ratio,
        pair_total,
        color=PAIR_COLOUR,
        marker="o",
        markersize=3,
        label="pair model, total (eq. 3)",
    )
    ax.set_xlabel(r"$d/d_0$")
    ax.set_ylabel(r"non-dimensional force $f/(K_0 h_0/d_0)$")
    ax.grid(alpha=0.3)
    ax.legend()
    return save_figure(fig, path)


def _cell_edges(values, name):
    values = np.asarray(values, dtype=float)
    if values.ndim != 1 or values.size == 0:
        raise ValueError(f"{name} must be a non-empty 1-D array")
    if values.size == 1:
        half = 0.5 * abs(values[0]) if values[0] else 0.5
        return np.array([values[0] - half, values[0] + half])
    if np.any(np.diff(values) <= 0):
        raise ValueError(f"{name} must be strictly increasing")
    mid = 0.5 * (values[1:] + values[:-1])
    return np.concatenate([[2 * values[0] - mid[0]], mid, [2 * values[-1] - mid[-1]]])


def plot_heatmap(
    path,
    x_values,
    y_values,
    z,
    *,
    xlabel,
    ylabel,
    best=None,
    title="",
    cbar_label="accuracy index (%)",
    vmin=None,
    vmax=None,
    flagged=(),
    flag_label="did not come to rest",
):
    """Score of a parameter sweep over two parameters (the paper's Fig. 4).

    Parameters
    ----------
    path : str or path-like
        Output file.
    x_values, y_values : array_like of float
        Strictly increasing parameter values (e.g. ``manning_n`` and
        ``critical_angle_deg``); cells are centred on them.
    z : array_like of float, shape (len(y_values), len(x_values))
        Score of each pair, ``z[j, i]`` at ``(x_values[i], y_values[j])``;
        NaN cells are left blank.
    xlabel, ylabel : str
    best : tuple of float or "max", optional
        Point ``(x, y)`` to mark with a star, or ``"max"`` for the cell of the
        largest score; nothing by default.
    title : str, optional
    cbar_label : str, optional
    vmin, vmax : float, optional
        Colour range; the range of ``z`` by default.
    flagged : sequence of (x, y), optional
        Points to cross out (runs not counted, e.g. still moving at the end),
        with ``flag_label`` in the legend.

    Returns
    -------
    matplotlib.figure.Figure

    Notes
    -----
    Values are written in the cells when there are at most 150 of them.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     fig = plot_heatmap(pathlib.Path(tmp) / "sweep.png", [0.05, 0.1],
    ...                        [5.0, 6.0], [[60.0, 66.0], [62.0, 64.0]],
    ...                        xlabel="manning_n", ylabel="critical_angle_deg",
    ...                        best="max")
    >>> sorted(t.get_text() for t in fig.axes[0].texts)
    ['60', '62', '64', '66']
    """
    x_edges = _cell_edges(x_values, "x_values")
    y_edges = _cell_edges(y_values, "y_values")
    x_values = np.asarray(x_values, dtype=float)
    y_values = np.asarray(y_values, dtype=float)
    z = np.asarray(z, dtype=float)
    if z.shape != (y_values.size, x_values.size):
        raise ValueError(
            f"z has shape {z.shape}, expected (len(y_values), len(x_values)) = "
            f"({y_values.size}, {x_values.size})"
        )
    fig = _new_figure((6.0, 4.8))
    ax = fig.add_subplot()
    mesh = ax.pcolormesh(
        x_edges, y_edges, np.ma.masked_invalid(z), cmap="viridis", vmin=vmin, vmax=vmax
    )
    fig.colorbar(mesh, ax=ax, label=cbar_label)
    if isinstance(best, str):
        if best != "max":
            raise ValueError(f"best must be (x, y), 'max' or None, got {best!r}")
        best = None
        if np.isfinite(z).any():
            j, i = np.unravel_index(np.nanargmax(z), z.shape)
            best = (x_values[i], y_values[j])
    star_cell = None
    if best is not None:
        bx, by = (float(v) for v in best)
        ax.plot(
            [bx],
            [by],
            marker="*",
            markersize=16,
            color="red",
            markeredgecolor="white",
            linestyle="none",
        )
        star_cell = (
            int(np.searchsorted(y_edges, by)) - 1,
            int(np.searchsorted(x_edges, bx)) - 1,
        )
    flagged = [(float(x), float(y)) for x, y in flagged]
    if flagged:
        ax.plot(
            [x for x, _ in flagged],
            [y for _, y in flagged],
            marker="x",
            markersize=14,
            color="red",
            linestyle="none",
            label=flag_label,
        )
        ax.legend(loc="upper right", fontsize=8, framealpha=0.8)
    if z.size <= MAX_ANNOTATED_CELLS:
        for j, y in enumerate(y_values):
            for i, x in enumerate(x_values):
                if not np.isfinite(z[j, i]):
                    continue
                r, g, b, _ = mesh.cmap(mesh.norm(z[j, i]))
                dark = 0.299 * r + 0.587 * g + 0.114 * b < 0.5
                ty = y
                if (j, i) == star_cell:  # keep the value clear of the star
                    ty = y - 0.3 * (y_edges[j + 1] - y_edges[j])
                ax.text(
                    x,
                    ty,
                    f"{z[j, i]:.0f}",
                    ha="center",
                    va="center",
                    fontsize=8,
                    color="white" if dark else "black",
                )
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    if title:
        ax.set_title(title)
    return save_figure(fig, path)
