"""Figures of runs, scores and parameter sweeps (matplotlib, no global state).

Every figure is a :class:`matplotlib.figure.Figure` drawn on its own
:class:`~matplotlib.backends.backend_agg.FigureCanvasAgg`: the module never
touches ``pyplot`` nor the active backend. Figures are saved atomically (a
temporary file in the target folder, then :func:`os.replace`); the format
follows the suffix of ``path`` (:mod:`landlab_dipm.figures`). Each ``plot_*``
function returns the saved figure so that callers and tests can inspect it.
The maps are here, the charts (interaction curve, heat maps) in
:mod:`landlab_dipm.charts`.

Maps take node arrays in Landlab order (row 0 at the bottom) and draw them
with ``origin="lower"`` over the map extent of ``grid_geometry = (x0, y0, dx,
nrows, ncols)``, ``(x0, y0)`` being the centre of the lower-left cell.
"""

import math
from collections.abc import Mapping

import numpy as np
from matplotlib.colors import ListedColormap, to_rgba
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from landlab_dipm.charts import plot_heatmap, plot_interaction_curve
from landlab_dipm.figures import _new_figure, save_figure
from landlab_dipm.gradient import axis_gradient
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


def hillshade(z_node, shape, dx, azimuth=315.0, altitude=45.0):
    """Hillshade (illumination 0..1) of a node elevation array.

    Lambertian shading ``max(n . s, 0)`` of the surface normal ``n`` (central
    differences, one-sided at the border and next to no data) under a sun at
    ``azimuth`` (degrees clockwise from north) and ``altitude`` (degrees above
    the horizon). No contrast stretch, so a flat surface gets
    ``sin(altitude)`` and planes stay constant.

    Not :meth:`matplotlib.colors.LightSource.hillshade`: that one stretches
    the intensity of any image but a plane to its own range (darkest cell 0,
    brightest 1, so a flat floor's shade depends on the hills around it),
    computes in float32 and has no rule for no data; the maps would change.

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
    dz_dy = axis_gradient(z, dx, axis=0)
    dz_dx = axis_gradient(z, dx, axis=1)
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
