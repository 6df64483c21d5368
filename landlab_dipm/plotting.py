"""Figures of runs, scores and parameter sweeps (matplotlib, no global state).

Every figure is a :class:`matplotlib.figure.Figure` drawn on its own
:class:`~matplotlib.backends.backend_agg.FigureCanvasAgg`: the module never
touches ``pyplot`` nor the active backend. Figures are saved atomically (a
temporary file in the target folder, then :func:`os.replace`); the format
follows the suffix of ``path``. Each ``plot_*`` function returns the saved
figure so that callers and tests can inspect it.

Maps take node arrays in Landlab order (row 0 at the bottom) and draw them
with ``origin="lower"`` over the map extent of ``grid_geometry = (x0, y0, dx,
nrows, ncols)``, ``(x0, y0)`` being the centre of the lower-left cell.
"""

import math
import os
import secrets
from collections.abc import Mapping
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.colors import ListedColormap, to_rgba
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from landlab_dipm.map_furniture import add_map_furniture
from landlab_dipm.scoring import ERROR_CLASSES

__all__ = [
    "hillshade",
    "save_figure",
    "plot_runout_map",
    "plot_error_classes",
    "plot_interaction_curve",
    "plot_heatmap",
]

SOURCE_COLOUR = "#4d4d4d"
INUNDATION_COLOUR = "#ff7f0e"
OBSERVED_COLOUR = "black"
MAX_ANNOTATED_CELLS = 150


def _extent(grid_geometry):
    """Map extent ``(left, right, bottom, top)`` of the cells of a grid.

    Examples
    --------
    >>> _extent((10.0, 20.0, 2.0, 3, 4))
    (9.0, 17.0, 19.0, 25.0)
    """
    x0, y0, dx, nrows, ncols = grid_geometry
    half = 0.5 * dx
    return (
        float(x0 - half),
        float(x0 + (ncols - 0.5) * dx),
        float(y0 - half),
        float(y0 + (nrows - 0.5) * dx),
    )


def _node_image(values, shape, name="values"):
    """Node array (Landlab order) as a ``(nrows, ncols)`` image for ``origin="lower"``.

    Node ``k`` lands at ``[k // ncols, k % ncols]``: row 0 is the bottom row.

    Examples
    --------
    >>> _node_image([0, 1, 2, 3, 4, 5], (2, 3)).tolist()
    [[0, 1, 2], [3, 4, 5]]
    """
    values = np.asarray(values)
    nrows, ncols = (int(v) for v in shape)
    if values.size != nrows * ncols:
        raise ValueError(
            f"{name} has {values.size} entries, expected {nrows * ncols} "
            f"for shape ({nrows}, {ncols})"
        )
    return values.reshape(nrows, ncols)


def _check_geometry(shape, grid_geometry):
    nrows, ncols = (int(v) for v in shape)
    if (int(grid_geometry[3]), int(grid_geometry[4])) != (nrows, ncols):
        raise ValueError(
            f"shape {tuple(shape)} does not match grid_geometry rows and "
            f"columns {tuple(grid_geometry[3:5])}"
        )


def _new_figure(figsize):
    fig = Figure(figsize=figsize, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def save_figure(fig, path, dpi=150):
    """Save ``fig`` to ``path`` through a temporary file in the same folder."""
    path = Path(path)
    folder = path.parent
    if not folder.is_dir():
        raise ValueError(f"output folder {str(folder)!r} does not exist")
    fmt = path.suffix.lstrip(".").lower() or "png"
    # a name of our own opened with "x" (not mkstemp): the file gets the
    # permissions of the umask, like any other output
    tmp = folder / f".{path.name}.{os.getpid()}.{secrets.token_hex(6)}.tmp"
    try:
        with open(tmp, "xb") as fh:
            fig.savefig(fh, format=fmt, dpi=dpi)
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return fig


def _nan_gradient(z, dx, axis):
    """Central differences, one-sided next to NaN or the border, 0 if isolated."""
    pad = [(0, 0), (0, 0)]
    pad[axis] = (1, 1)
    zp = np.pad(z, pad, constant_values=np.nan)
    n = z.shape[axis]
    lo, mid, hi = (zp.take(np.arange(i, i + n), axis=axis) for i in range(3))
    central = (hi - lo) / (2.0 * dx)
    forward = (hi - mid) / dx
    backward = (mid - lo) / dx
    one_sided = np.where(np.isfinite(forward), forward, backward)
    grad = np.where(np.isfinite(central), central, one_sided)
    return np.where(np.isfinite(grad), grad, 0.0)


def hillshade(z_node, shape, dx, azimuth=315.0, altitude=45.0):
    """Hillshade (illumination 0..1) of a node elevation array.

    Lambertian shading ``max(n . s, 0)`` of the surface normal ``n`` (central
    differences, one-sided at the border and next to no data) under a sun at
    ``azimuth`` (degrees clockwise from north) and ``altitude`` (degrees above
    the horizon). No contrast stretch, so a flat surface gets
    ``sin(altitude)`` and planes stay constant.

    Parameters
    ----------
    z_node : array_like of float
        Elevation at node (Landlab order); NaN is no data.
    shape : tuple of int
        ``(nrows, ncols)``.
    dx : float
        Cell size, in the units of ``z_node``.
    azimuth, altitude : float, optional
        Direction of the light (default: from the north-west, 45 degrees up).

    Returns
    -------
    ndarray of float, shape (nrows, ncols)
        Row 0 at the bottom (for ``origin="lower"``); NaN where ``z_node`` is.

    Examples
    --------
    >>> import numpy as np
    >>> h = hillshade(np.zeros(6), (2, 3), 1.0)
    >>> h.shape, round(float(h[0, 0]), 4)
    ((2, 3), 0.7071)
    """
    z = _node_image(np.asarray(z_node, dtype=float), shape, "z_node").copy()
    missing = ~np.isfinite(z)
    z[missing] = np.nan
    dz_dy = _nan_gradient(z, dx, axis=0)
    dz_dx = _nan_gradient(z, dx, axis=1)
    az, alt = math.radians(azimuth), math.radians(altitude)
    sx, sy, sz = (
        math.sin(az) * math.cos(alt),
        math.cos(az) * math.cos(alt),
        math.sin(alt),
    )
    shade = (sz - dz_dx * sx - dz_dy * sy) / np.sqrt(1.0 + dz_dx**2 + dz_dy**2)
    shade = np.clip(shade, 0.0, 1.0)
    shade[missing] = np.nan
    return shade


def _map_axes(fig, title):
    ax = fig.add_subplot()
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.ticklabel_format(useOffset=False, style="plain")
    if title:
        ax.set_title(title)
    return ax


def _show(ax, image, grid_geometry, cmap, limits, alpha=None):
    """Draw a ``(nrows, ncols)`` node image (row 0 at the bottom) in map units."""
    ax.imshow(
        image,
        cmap=cmap,
        vmin=limits[0],
        vmax=limits[1],
        alpha=alpha,
        origin="lower",
        extent=_extent(grid_geometry),
        interpolation="nearest",
    )


def _draw_hillshade(ax, elevation, shape, grid_geometry):
    shade = hillshade(elevation, shape, grid_geometry[2])
    cmap = ListedColormap(np.linspace(0.55, 1.0, 256)[:, None].repeat(3, axis=1))
    _show(ax, np.ma.masked_invalid(shade), grid_geometry, cmap, (0.0, 1.0))


def _draw_mask(ax, mask, grid_geometry, colour, alpha):
    """Draw the true cells of a 2D ``mask`` in one colour, the rest clear."""
    cmap = ListedColormap([colour])
    image = np.ma.masked_where(~mask, np.zeros(mask.shape))
    _show(ax, image, grid_geometry, cmap, (0.0, 1.0), alpha)


def _draw_outline(ax, mask, grid_geometry, colour):
    """Contour at 0.5 of a 2D mask, padded so zones on the border close."""
    if not mask.any():
        return False
    x0, y0, dx, nrows, ncols = grid_geometry
    padded = np.pad(mask.astype(float), 1)
    x = x0 + dx * np.arange(-1, ncols + 1)
    y = y0 + dx * np.arange(-1, nrows + 1)
    ax.contour(x, y, padded, levels=[0.5], colors=[colour], linewidths=1.2)
    return True


def _format_text(extra_text):
    if extra_text is None:
        return ""
    if isinstance(extra_text, Mapping):
        lines = []
        for key, value in extra_text.items():
            if isinstance(value, float | np.floating):
                value = f"{float(value):.4g}"
            lines.append(f"{key}: {value}")
        return "\n".join(lines)
    return str(extra_text)


def _text_box(ax, text):
    if text:
        ax.text(
            0.02,
            0.98,
            text,
            transform=ax.transAxes,
            va="top",
            ha="left",
            fontsize=9,
            bbox={"boxstyle": "round", "facecolor": "white", "alpha": 0.85},
        )


def plot_runout_map(
    path,
    *,
    elevation,
    shape,
    grid_geometry,
    source_mask,
    simulated_mask,
    observed_mask=None,
    title="",
    extra_text=None,
    crs=None,
):
    """Map of a run in the style of the paper's Fig. 3.

    Hillshade in grey, collapsed (source) cells in dark grey, simulated
    inundation in semi-transparent orange, observed affected area outlined in
    black, axes in map metres.

    Parameters
    ----------
    path : str or path-like
        Output file (format from the suffix, e.g. ``.png``).
    elevation : array_like of float
        Elevation at node (NaN no data).
    shape : tuple of int
        ``(nrows, ncols)``.
    grid_geometry : tuple
        ``(x0, y0, dx, nrows, ncols)``.
    source_mask, simulated_mask : array_like of bool or uint8
        Source cells and simulated affected cells at node.
    observed_mask : array_like of bool or uint8, optional
        Observed affected cells at node, drawn as an outline.
    title : str, optional
    extra_text : str or dict, optional
        Text for a box in the upper left (e.g. ``{"accuracy index (%)": 66.2}``;
        floats are written with four significant digits).
    crs : CRS or str, optional
        The grid's CRS: written under the map, and the north arrow points to
        true north (:mod:`landlab_dipm.map_furniture`).

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> import pathlib, tempfile
    >>> import numpy as np
    >>> z = np.arange(12.0)
    >>> src = z >= 10
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     fig = plot_runout_map(pathlib.Path(tmp) / "run.png", elevation=z,
    ...                           shape=(3, 4), grid_geometry=(0.5, 0.5, 1.0, 3, 4),
    ...                           source_mask=src, simulated_mask=z >= 4,
    ...                           observed_mask=z >= 5,
    ...                           extra_text={"accuracy index (%)": 75.0})
    >>> len(fig.axes[0].get_legend().get_texts())
    3
    """
    _check_geometry(shape, grid_geometry)
    source = _node_image(source_mask, shape, "source_mask").astype(bool)
    simulated = _node_image(simulated_mask, shape, "simulated_mask").astype(bool)
    fig = _new_figure((7.0, 6.0))
    ax = _map_axes(fig, title)
    _draw_hillshade(ax, elevation, shape, grid_geometry)
    _draw_mask(ax, simulated & ~source, grid_geometry, INUNDATION_COLOUR, 0.6)
    _draw_mask(ax, source, grid_geometry, SOURCE_COLOUR, 0.9)
    handles = [
        Patch(color=SOURCE_COLOUR, alpha=0.9, label="collapsed (source) area"),
        Patch(color=INUNDATION_COLOUR, alpha=0.6, label="simulated inundation"),
    ]
    if observed_mask is not None:
        observed = _node_image(observed_mask, shape, "observed_mask").astype(bool)
        if _draw_outline(ax, observed, grid_geometry, OBSERVED_COLOUR):
            handles.append(
                Line2D([], [], color=OBSERVED_COLOUR, label="observed affected area")
            )
    left, right, bottom, top = _extent(grid_geometry)
    ax.set_xlim(left, right)
    ax.set_ylim(bottom, top)
    ax.legend(handles=handles, loc="lower right", fontsize=8, framealpha=0.85)
    _text_box(ax, _format_text(extra_text))
    add_map_furniture(ax, (left, right, bottom, top), crs)
    return save_figure(fig, path)


def plot_error_classes(
    path, classes, *, shape, grid_geometry, elevation=None, title="", crs=None
):
    """Map of the TP / FP / FN / TN classes of a run.

    The classes come from :func:`landlab_dipm.scoring.error_classes`.

    Parameters
    ----------
    path : str or path-like
        Output file.
    classes : array_like of uint8
        Class code at node (0 no data, 1..4 as in
        :data:`~landlab_dipm.scoring.ERROR_CLASSES`).
    shape : tuple of int
        ``(nrows, ncols)``.
    grid_geometry : tuple
        ``(x0, y0, dx, nrows, ncols)``.
    elevation : array_like of float, optional
        Elevation at node, drawn as a hillshade under the classes.
    title : str, optional
    crs : CRS or str, optional
        As in :func:`plot_runout_map`.

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> import pathlib, tempfile
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     fig = plot_error_classes(pathlib.Path(tmp) / "cls.png", [1, 2, 3, 4],
    ...                              shape=(2, 2), grid_geometry=(0.5, 0.5, 1.0, 2, 2))
    >>> [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    ['TP (1)', 'FP (1)', 'FN (1)', 'TN (1)']
    """
    _check_geometry(shape, grid_geometry)
    img = _node_image(classes, shape, "classes").astype(np.int64)
    codes = sorted(ERROR_CLASSES)
    if img.size and (img.min() < 0 or img.max() > codes[-1]):
        raise ValueError(f"classes must hold codes 0..{codes[-1]}")
    fig = _new_figure((7.0, 6.0))
    ax = _map_axes(fig, title)
    alpha = 1.0
    if elevation is not None:
        _draw_hillshade(ax, elevation, shape, grid_geometry)
        alpha = 0.7
    cmap = ListedColormap([to_rgba(ERROR_CLASSES[k][1]) for k in codes])
    limits = (codes[0] - 0.5, codes[-1] + 0.5)
    _show(ax, np.ma.masked_equal(img, 0), grid_geometry, cmap, limits, alpha)
    counts = np.bincount(img.ravel(), minlength=codes[-1] + 1)
    handles = [
        Patch(
            facecolor=ERROR_CLASSES[k][1],
            edgecolor="0.4",
            label=f"{ERROR_CLASSES[k][0]} ({int(counts[k])})",
        )
        for k in codes
    ]
    ax.legend(handles=handles, loc="lower right", fontsize=8, framealpha=0.85)
    add_map_furniture(ax, _extent(grid_geometry), crs)
    return save_figure(fig, path)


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
        color=INUNDATION_COLOUR,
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
