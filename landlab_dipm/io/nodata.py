"""No-data cells inside the DEM: found before the run, never a silent sink.

A hole of no-data (NaN elevation) on a runout path would swallow the columns
that reach it. :func:`check_nodata` refuses an area whose failures can reach
such a hole unless ``area.toml`` says what a flow does there (``[dem] nodata
= "wall"`` or ``"sink"``). "Can reach" is a cheap, conservative test:
:func:`downhill_reach` floods from the failure cells to every neighbour (of
8) that is not higher, so it covers every steepest-descent path and more.
No-data connected to the DEM's border is the edge of the DEM, not a hole:
what flows there is outflow over the edge of the data (reported apart as
no-data outflow by the component).
"""

import numpy as np
from scipy import ndimage

from .errors import AreaError

__all__ = ["downhill_reach", "nodata_holes", "check_nodata"]

_EIGHT = np.ones((3, 3), dtype=bool)
_SHOWN = 3


def _shifts():
    return [(dr, dc) for dr in (-1, 0, 1) for dc in (-1, 0, 1) if (dr, dc) != (0, 0)]


def _shift(a, dr, dc, fill):
    """``out[r, c] = a[r - dr, c - dc]`` (``fill`` where that is off the grid)."""
    out = np.full_like(a, fill)
    nr, nc = a.shape
    rs = slice(max(dr, 0), nr + min(dr, 0))
    cs = slice(max(dc, 0), nc + min(dc, 0))
    rf = slice(max(-dr, 0), nr + min(-dr, 0))
    cf = slice(max(-dc, 0), nc + min(-dc, 0))
    out[rs, cs] = a[rf, cf]
    return out


def downhill_reach(z, sources):
    """Cells reachable from ``sources`` by 8-connected paths that never climb.

    Parameters
    ----------
    z : ndarray (nrows, ncols)
        Elevation, NaN where no data.
    sources : ndarray of bool (nrows, ncols)

    Returns
    -------
    ndarray of bool
        The reached cells with data, plus the no-data cells next to them.

    Examples
    --------
    >>> z = np.array([[3.0, 2.0, 1.0, np.nan], [3.0, 4.0, 5.0, 6.0]])
    >>> src = np.zeros(z.shape, bool); src[0, 0] = True
    >>> downhill_reach(z, src).astype(int).tolist()
    [[1, 1, 1, 1], [1, 0, 0, 0]]
    """
    z = np.asarray(z, dtype=float)
    data = np.isfinite(z)
    reached = np.asarray(sources, dtype=bool) & data
    zz = np.where(data, z, np.inf)
    while True:
        grown = reached.copy()
        for dr, dc in _shifts():
            src = _shift(reached, dr, dc, False)
            zsrc = _shift(zz, dr, dc, np.inf)
            grown |= src & data & (zz <= zsrc)
        if (grown == reached).all():
            break
        reached = grown
    touched = ndimage.binary_dilation(reached, structure=_EIGHT)
    return reached | (touched & ~data)


def nodata_holes(z):
    """No-data cells not connected (8-wise) to the border of the grid.

    Examples
    --------
    >>> z = np.ones((4, 4)); z[1, 1] = np.nan; z[0, 3] = np.nan
    >>> int(nodata_holes(z).sum()), bool(nodata_holes(z)[1, 1])
    (1, True)
    """
    nan = ~np.isfinite(np.asarray(z, dtype=float))
    labels, n = ndimage.label(nan, structure=_EIGHT)
    if n == 0:
        return nan
    edge = np.unique(
        np.concatenate([labels[0], labels[-1], labels[:, 0], labels[:, -1]])
    )
    return nan & ~np.isin(labels, edge[edge > 0])


def check_nodata(z_at_node, geo, failure_ids_at_node, policy, label):
    """Refuse, under policy ``"refuse"``, failures that can reach a no-data hole.

    Parameters
    ----------
    z_at_node : ndarray
        Elevation at node (NaN where no data).
    geo : RasterGeo
    failure_ids_at_node : ndarray of int
        ``>= 0`` under a failure.
    policy : {"refuse", "wall", "sink"}
    label : str
        The DEM's name in the message.

    Returns
    -------
    int
        The number of reachable no-data hole cells (0 under any policy when
        none is reachable).

    Raises
    ------
    AreaError
        Under ``"refuse"`` when some hole is reachable: naming the count, the
        first cells (map coordinates) and how to choose ``wall`` or ``sink``.
    """
    z = geo.to_band(np.asarray(z_at_node, dtype=float))
    holes = nodata_holes(z)
    if not holes.any():
        return 0
    sources = geo.to_band(np.asarray(failure_ids_at_node) >= 0)
    hit = holes & downhill_reach(z, sources)
    count = int(hit.sum())
    if count and policy == "refuse":
        rows, cols = np.nonzero(hit)
        left, _, _, top = geo.bounds
        cells = ", ".join(
            f"({left + (c + 0.5) * geo.dx:.0f}, {top - (r + 0.5) * geo.dx:.0f})"
            for r, c in list(zip(rows, cols, strict=True))[:_SHOWN]
        )
        raise AreaError(
            label,
            f"{count} no-data cells inside the DEM lie downhill of the failures "
            f"(first at x, y = {cells}): fill them, or say in area.toml what a "
            'flow does there: [dem] nodata = "wall" (stops at them) or "sink" '
            "(is lost into them, reported apart)",
        )
    return count
