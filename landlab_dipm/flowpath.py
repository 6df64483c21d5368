"""Runout measured along the flow path, not in a straight line.

AvaFrame's AIMEC (Fischer 2013; AvaFrame documentation, "ana3AIMEC") scores a
run in a coordinate system that follows the avalanche path: ``s`` runs along
the thalweg from the release area, and the runout is the largest ``s`` the
flow reaches; simulated and reference runouts are compared as ``delta s``.
AIMEC takes the path as a line drawn by the user. A study area here has no
such line, so the path coordinate of a cell is its *travel distance* from the
crown: the length of the shortest 8-connected route from the crown (the
highest source cell) to the cell that stays on affected ground (a corridor:
the simulated and observed zones of the failure and its source cells),
diagonal steps counting ``sqrt(2) dx``. On a straight slope it equals the
straight-line distance; where the flow turns around a spur it is longer, as
the distance the mass travelled is.

Arrays are node arrays in Landlab order (see ``DEVELOPERS.md``).
"""

import math

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

__all__ = ["travel_distance", "runout_along_path"]

_STEPS = ((0, 1), (1, -1), (1, 0), (1, 1))


def travel_distance(corridor, start, shape, dx):
    """Shortest 8-connected distance from ``start`` to every corridor cell.

    Parameters
    ----------
    corridor : array_like of bool
        Cells one may travel through, one entry per node.
    start : int
        Node id to start from (must lie in the corridor).
    shape : tuple of int
        ``(nrows, ncols)``.
    dx : float
        Cell size; a side step is ``dx``, a diagonal one ``sqrt(2) dx``.

    Returns
    -------
    ndarray of float
        Distance at every node; ``inf`` outside the corridor and on corridor
        cells not connected to ``start``.

    Examples
    --------
    One row of three 10 m cells, then up one cell at the right end:

    >>> c = [1, 1, 1, 0, 0, 1]  # nodes 0 1 2 (bottom row), 5 above node 2
    >>> d = travel_distance(c, 0, (2, 3), 10.0)
    >>> [round(float(v), 2) for v in d]
    [0.0, 10.0, 20.0, inf, inf, 24.14]
    """
    nrows, ncols = (int(v) for v in shape)
    inside = np.asarray(corridor, dtype=bool).reshape(nrows, ncols)
    if not inside.flat[int(start)]:
        raise ValueError(f"start node {start} is not in the corridor")
    local = np.full(inside.shape, -1, dtype=np.int64)
    local[inside] = np.arange(int(inside.sum()))
    rows, cols, weights = [], [], []
    for dr, dc in _STEPS:
        a = local[max(0, -dr) : nrows - max(0, dr), max(0, -dc) : ncols - max(0, dc)]
        b = local[max(0, dr) : nrows + min(0, dr), max(0, dc) : ncols + min(0, dc)]
        both = (a >= 0) & (b >= 0)
        rows.append(a[both])
        cols.append(b[both])
        weights.append(np.full(int(both.sum()), dx * math.hypot(dr, dc)))
    n = int(inside.sum())
    graph = coo_matrix(
        (np.concatenate(weights), (np.concatenate(rows), np.concatenate(cols))),
        shape=(n, n),
    ).tocsr()
    dist = dijkstra(graph, directed=False, indices=int(local.flat[int(start)]))
    out = np.full(nrows * ncols, np.inf)
    out[inside.ravel()] = dist
    return out


def runout_along_path(zone, corridor, source, elevation, grid_geometry):
    """Runout of ``zone`` along the flow path from the crown of ``source``.

    Parameters
    ----------
    zone : array_like of bool
        The cells whose furthest travel distance is the runout (a simulated
        or an observed zone), one entry per node.
    corridor : array_like of bool
        Where the path may run; the zone and the source are added to it.
        Give the same corridor to a simulated and an observed zone so both
        runouts are measured on one path.
    source : array_like of bool
        The failure's source cells; the crown is the highest of them.
    elevation : array_like of float
        Elevation at node (NaN cannot be the crown).
    grid_geometry : tuple
        ``(x0, y0, dx, nrows, ncols)``.

    Returns
    -------
    float
        The largest travel distance from the crown over the zone's cells
        connected to it (map units); NaN when the zone is empty, no source
        cell has an elevation, or no zone cell is connected to the crown.

    Examples
    --------
    A U-turn: down the left column, across the bottom, up the right column
    (3 x 3 cells of 10 m, the crown at the top left, node 6):

    >>> z = np.array([1.0, 0.5, 1.0, 2.0, 9.0, 2.0, 3.0, 9.0, 3.0])
    >>> u = np.array([1, 1, 1, 1, 0, 1, 1, 0, 1], bool)
    >>> src = np.zeros(9, bool); src[6] = True
    >>> round(runout_along_path(u, u, src, z, (0.0, 0.0, 10.0, 3, 3)), 2)
    48.28
    """
    x0, y0, dx, nrows, ncols = grid_geometry
    n = int(nrows) * int(ncols)
    zone = np.asarray(zone, dtype=bool)
    source = np.asarray(source, dtype=bool)
    elevation = np.asarray(elevation, dtype=float)
    for name, arr in (("zone", zone), ("source", source), ("elevation", elevation)):
        if arr.shape != (n,):
            raise ValueError(f"{name} has shape {arr.shape}, expected ({n},)")
    candidates = np.flatnonzero(source & np.isfinite(elevation))
    if not zone.any() or candidates.size == 0:
        return math.nan
    crown = int(candidates[np.argmax(elevation[candidates])])
    path = np.asarray(corridor, dtype=bool) | zone | source
    dist = travel_distance(path, crown, (nrows, ncols), float(dx))[zone]
    dist = dist[np.isfinite(dist)]
    return float(dist.max()) if dist.size else math.nan
