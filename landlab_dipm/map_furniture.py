"""Map furniture for the quick-look maps: scale bar, north arrow, CRS, ticks.

The maps are drawn in the DEM's projected CRS (metres), ``y`` up. On such a
map *grid* north is straight up, but true north differs from it by the
meridian convergence (up to a few degrees away from a zone's central
meridian): with the CRS known, :func:`true_north_angle` computes it with
pyproj and the arrow points to true north.
"""

import math

import numpy as np
from matplotlib import ticker
from mpl_toolkits.axes_grid1.anchored_artists import AnchoredSizeBar

__all__ = [
    "add_map_furniture",
    "crs_label",
    "nice_length",
    "set_map_ticks",
    "true_north_angle",
]


def nice_length(span):
    """A round scale-bar length: the largest 1, 2 or 5 x 10**k up to ``span / 4``.

    Examples
    --------
    >>> [nice_length(s) for s in (2000.0, 810.0, 95.0)]
    [500.0, 200.0, 20.0]
    """
    target = float(span) / 4.0
    if not (math.isfinite(target) and target > 0):
        raise ValueError(f"span must be > 0, got {span!r}")
    scale = 10.0 ** math.floor(math.log10(target))
    return float(max(s * scale for s in (1.0, 2.0, 5.0) if s * scale <= target))


def crs_label(crs):
    """``"EPSG:6680 - JGD2011 / Japan Plane Rectangular CS XII"`` for a CRS.

    Examples
    --------
    >>> crs_label("EPSG:32654")
    'EPSG:32654 - WGS 84 / UTM zone 54N'
    >>> crs_label(None)
    'CRS unknown'
    """
    if crs is None:
        return "CRS unknown"
    from pyproj import CRS

    c = CRS.from_user_input(crs)
    code = c.to_epsg()
    return f"EPSG:{code} - {c.name}" if code else c.name


def true_north_angle(crs, x, y):
    """Angle (degrees, counter-clockwise from map up) of true north at ``(x, y)``.

    Parameters
    ----------
    crs : CRS or str
        A projected CRS.
    x, y : float
        A point in it (the map centre).

    Returns
    -------
    float
        0 where grid north is true north; NaN when the CRS cannot be
        transformed to longitude/latitude.

    Examples
    --------
    On a zone's central meridian grid north is true north; 3 degrees east of
    it, at 43 N, true north leans west (to the left) by about
    3 x sin(43 deg) = 2 degrees:

    >>> abs(round(true_north_angle("EPSG:32654", 500000.0, 4760000.0), 3))
    0.0
    >>> from pyproj import Transformer
    >>> t = Transformer.from_crs("EPSG:4326", "EPSG:32654", always_xy=True)
    >>> x, y = t.transform(144.0, 43.0)
    >>> round(true_north_angle("EPSG:32654", x, y), 1)
    2.0
    """
    from pyproj import CRS, Transformer

    try:
        c = CRS.from_user_input(crs)
        to_geo = Transformer.from_crs(c, c.geodetic_crs, always_xy=True)
        to_map = Transformer.from_crs(c.geodetic_crs, c, always_xy=True)
        lon, lat = to_geo.transform(x, y)
        x2, y2 = to_map.transform(lon, lat + 0.01)
    except Exception:  # noqa: BLE001 - any pyproj failure means "unknown"
        return math.nan
    if not all(math.isfinite(v) for v in (x2, y2)):
        return math.nan
    return math.degrees(math.atan2(-(x2 - x), y2 - y))


def set_map_ticks(ax, width, height):
    """At most 5 ticks per axis, fewer on the narrow one, labels never touching.

    Map coordinates are 6 or 7 digits; on a map narrower than it is tall
    the x axis gets ``max(2, round(5 * width / height))`` ticks at most, and
    its labels are turned 30 degrees when it gets fewer than 4, so they
    cannot run into each other (``361100361200...``).
    """
    ratio = width / height if height > 0 else 1.0
    nx = max(2, min(5, round(5 * ratio)))
    ny = max(2, min(5, round(5 / ratio))) if ratio > 1 else 5
    ax.xaxis.set_major_locator(ticker.MaxNLocator(nbins=nx, min_n_ticks=2))
    ax.yaxis.set_major_locator(ticker.MaxNLocator(nbins=ny, min_n_ticks=2))
    if nx < 4:
        ax.tick_params(axis="x", labelrotation=30)


def add_map_furniture(ax, extent, crs=None):
    """Scale bar (lower left), north arrow (upper right), CRS label (bottom).

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        A map in metres with equal aspect.
    extent : tuple
        ``(left, right, bottom, top)`` of the map.
    crs : CRS or str, optional
        The map's CRS, written under the map and used for true north.

    Returns
    -------
    dict
        ``scale_m`` (the bar's length), ``north_deg`` (the arrow's angle from
        up, counter-clockwise) and ``crs`` (the label).

    Examples
    --------
    >>> from matplotlib.figure import Figure
    >>> ax = Figure().add_subplot()
    >>> out = add_map_furniture(ax, (0.0, 1000.0, 0.0, 800.0), "EPSG:32654")
    >>> out["scale_m"], out["crs"]
    (200.0, 'EPSG:32654 - WGS 84 / UTM zone 54N')
    """
    left, right, bottom, top = (float(v) for v in extent)
    width, height = right - left, top - bottom
    set_map_ticks(ax, width, height)
    length = nice_length(width)
    text = f"{length / 1000:g} km" if length >= 1000 else f"{length:g} m"
    bar = AnchoredSizeBar(
        ax.transData,
        length,
        text,
        loc="lower left",
        pad=0.5,
        borderpad=0.6,
        sep=4,
        frameon=True,
        size_vertical=height / 150,
        color="black",
        fontproperties={"size": 8},
    )
    bar.patch.set_alpha(0.8)
    ax.add_artist(bar)
    angle = 0.0
    if crs is not None:
        angle = true_north_angle(crs, left + width / 2, bottom + height / 2)
        angle = 0.0 if not math.isfinite(angle) else angle
    a = math.radians(angle)
    base = (0.93, 0.84)
    tip = (base[0] - 0.09 * math.sin(a), base[1] + 0.09 * math.cos(a))
    ax.annotate(
        "",
        xy=tip,
        xytext=base,
        xycoords="axes fraction",
        arrowprops={"arrowstyle": "-|>", "color": "black", "lw": 1.5},
    )
    ax.text(
        *base,
        "N",
        transform=ax.transAxes,
        ha="center",
        va="top",
        fontsize=10,
        fontweight="bold",
    )
    label = crs_label(crs)
    ax.figure.supxlabel(label, fontsize=7, color="0.3")
    return {"scale_m": length, "north_deg": float(np.round(angle, 3)), "crs": label}
