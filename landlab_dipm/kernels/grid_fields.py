"""Particle to grid: flow depth, running maxima, affected nodes, footprints.

The flow depth at a node is the particle volume given to it divided by the
cell area ``dx**2``. A column of volume ``V`` and height ``h`` stands for the
area ``A = V / h`` it covers; its volume is spread uniformly over a square of
that area centred on it, and each node's cell receives the share of the square
it overlaps (:func:`scatter_footprints`). The depth so obtained is a property
of the flow, not of the particle count: a cell fully under a flow of height
``h`` reads ``h`` at any spacing ``d0``, a cell half covered reads ``h/2``
(the old "cloud in cell" weights smeared each column over four cells whatever
its size). Parts of a square beyond the outermost nodes go to the edge cells,
so the weights of each column sum to one and the grid holds exactly the
particle volume. :func:`covered_depth` reads the same squares as the
fraction of each cell they cover and the depth of the flow over that part:
what the running maximum and the affected area are read from.
:func:`scatter_volume` keeps the bilinear weights for point
volumes. The scatters run serially: scattering under ``prange`` races and
loses volume.
"""

import math

import numpy as np
from numba import njit

__all__ = [
    "count_status",
    "covered_depth",
    "scatter_footprints",
    "mark_footprints",
    "scatter_volume",
    "update_maxima",
]


@njit(cache=True, inline="always")
def _overlap(lo, hi, k, n):
    """Length of ``[lo, hi]`` inside cell ``k`` of ``n`` (cell units).

    Cell ``k`` spans ``[k - 1/2, k + 1/2]``; the first and last cells reach
    to infinity, so the lengths over ``k = 0 .. n-1`` add up to ``hi - lo``.
    """
    a = -math.inf if k == 0 else k - 0.5
    b = math.inf if k == n - 1 else k + 0.5
    return max(0.0, min(hi, b) - max(lo, a))


@njit(cache=True, inline="always")
def _side(volume, h, h_min, max_side, dx):
    """Side (cell units) of the square a column covers: ``sqrt(V / h)``, ``h``
    floored at ``h_min``, the side capped at ``max_side`` (m)."""
    return min(math.sqrt(volume / max(h, h_min)), max_side) / dx


@njit(cache=True, inline="always")
def _spread_square(
    x, y, side, scale, factor, both, x0, y0, dx, nrows, ncols, first, second
):
    """Add a square of ``side`` (cell units) centred on ``(x, y)`` to the cells.

    Every node cell it overlaps, by ``wx`` along x and ``wy`` along y (cell
    units, :func:`_overlap`), gets ``scale * wy * wx`` added to ``first`` and,
    if ``both``, that times ``factor`` added to ``second``. Returns the node
    rows ``r0, r1`` the square may overlap (clipped to the grid).
    """
    half = 0.5 * side
    fx = (x - x0) / dx
    fy = (y - y0) / dx
    c0 = min(max(int(math.floor(fx - half + 0.5)), 0), ncols - 1)
    c1 = min(max(int(math.floor(fx + half + 0.5)), 0), ncols - 1)
    r0 = min(max(int(math.floor(fy - half + 0.5)), 0), nrows - 1)
    r1 = min(max(int(math.floor(fy + half + 0.5)), 0), nrows - 1)
    for r in range(r0, r1 + 1):
        wy = _overlap(fy - half, fy + half, r, nrows)
        if wy == 0.0:
            continue
        for c in range(c0, c1 + 1):
            w = scale * wy * _overlap(fx - half, fx + half, c, ncols)
            k = r * ncols + c
            first[k] += w
            if both:
                second[k] += w * factor
    return r0, r1


@njit(cache=True)
def _scatter_footprints(
    x, y, volume, h, active, vx, vy, rest_speed2, h_min, max_side,
    x0, y0, dx, nrows, ncols, depth, deposit, row_lo, row_hi,
):  # fmt: skip
    # Only rows row_lo..row_hi can hold anything: zero those; return the
    # rows written now (an empty range, (nrows, -1), if none).
    depth[row_lo * ncols : (row_hi + 1) * ncols] = 0.0
    if deposit.shape[0] > 0:
        deposit[row_lo * ncols : (row_hi + 1) * ncols] = 0.0
    inv_area = 1.0 / (dx * dx)
    written_lo = nrows
    written_hi = -1
    for i in range(x.shape[0]):
        if not active[i]:
            continue
        side = _side(volume[i], h[i], h_min, max_side, dx)
        v = volume[i] * inv_area / (side * side)
        at_rest = deposit.shape[0] > 0 and vx[i] * vx[i] + vy[i] * vy[i] < rest_speed2
        r0, r1 = _spread_square(
            x[i], y[i], side, v, 1.0, at_rest, x0, y0, dx, nrows, ncols, depth, deposit
        )
        written_lo = min(written_lo, r0)
        written_hi = max(written_hi, r1)
    return written_lo, written_hi


def scatter_footprints(
    x,
    y,
    volume,
    h,
    active,
    *,
    grid_geometry,
    depth,
    deposit=None,
    vx=None,
    vy=None,
    rest_speed=0.0,
    h_min=1e-3,
    max_side=math.inf,
    dirty_rows=None,
):
    """Depth at node of columns spread over the area they cover, in place.

    Column ``i`` covers the square of side ``sqrt(V_i / h_i)`` (``h_i``
    floored at ``h_min``, the side capped at ``max_side``) centred on it.

    Parameters
    ----------
    x, y, volume, h : ndarray of float
        Position (m), volume ``V`` (m3) and height ``h`` (m) per column.
    active : ndarray of bool
        Columns in the flow.
    grid_geometry : tuple
        ``(x0, y0, dx, nrows, ncols)``.
    depth : ndarray of float
        Output: flow depth at node (m) of all active columns.
    deposit : ndarray of float, optional
        Output: the same for the columns slower than ``rest_speed``; needs
        ``vx`` and ``vy``.
    dirty_rows : tuple of int, optional
        ``(first, last)`` node rows outside which ``depth`` and ``deposit``
        are known to be zero (what the previous call returned): only these
        are cleared. By default every node is.

    Returns
    -------
    tuple of int
        ``(first, last)`` node rows written (``(nrows, -1)`` if none), the
        ``dirty_rows`` of the next call.

    Examples
    --------
    A 2 m column covering 4 m2 centred on the corner of four 2 m cells puts
    a quarter of its 8 m3 in each (0.5 m deep); centred on a node, all of it:

    >>> import numpy as np
    >>> depth = np.zeros(9)
    >>> one = np.ones(1, bool)
    >>> scatter_footprints(np.array([1.0]), np.array([1.0]), np.array([8.0]),
    ...                    np.array([2.0]), one, depth=depth,
    ...                    grid_geometry=(0.0, 0.0, 2.0, 3, 3))
    (0, 1)
    >>> depth.reshape(3, 3).tolist()
    [[0.5, 0.5, 0.0], [0.5, 0.5, 0.0], [0.0, 0.0, 0.0]]
    >>> scatter_footprints(np.array([2.0]), np.array([2.0]), np.array([8.0]),
    ...                    np.array([2.0]), one, depth=depth, dirty_rows=(0, 1),
    ...                    grid_geometry=(0.0, 0.0, 2.0, 3, 3))
    (1, 2)
    >>> depth.reshape(3, 3).tolist()
    [[0.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 0.0]]
    """
    x0, y0, dx, nrows, ncols = grid_geometry
    if deposit is None:
        deposit = np.zeros(0)
        vx = vy = x
    elif vx is None or vy is None:
        raise ValueError("scatter_footprints: deposit needs vx and vy")
    lo, hi = (0, nrows - 1) if dirty_rows is None else dirty_rows
    lo, hi = max(int(lo), 0), min(int(hi), nrows - 1)
    written = _scatter_footprints(
        x, y, volume, h, active, vx, vy,
        float(rest_speed) ** 2, float(h_min), float(max_side),
        x0, y0, dx, nrows, ncols, depth, deposit, lo, hi,
    )  # fmt: skip
    return int(written[0]), int(written[1])


@njit(cache=True)
def _covered_depth(
    x, y, volume, h, active, h_min, max_side, min_cover,
    x0, y0, dx, nrows, ncols, cover, out,
):  # fmt: skip
    cover[:] = 0.0
    out[:] = 0.0
    for i in range(x.shape[0]):
        if not active[i]:
            continue
        side = _side(volume[i], h[i], h_min, max_side, dx)
        height = volume[i] / (side * side * dx * dx)
        _spread_square(
            x[i], y[i], side, 1.0, height, True, x0, y0, dx, nrows, ncols, cover, out
        )
    for k in range(out.shape[0]):
        if cover[k] > 0.0 and cover[k] >= min_cover:
            out[k] /= cover[k]
        else:
            out[k] = 0.0


def covered_depth(
    x, y, volume, h, active, *, grid_geometry, cover, out,
    min_cover=0.5, h_min=1e-3, max_side=math.inf,
):  # fmt: skip
    """Depth of the flow over the part of each cell it covers, in place.

    Column ``i`` covers the square of side ``sqrt(V_i / h_i)`` centred on it,
    as in :func:`scatter_footprints` (same floor and cap). ``cover`` is the
    fraction of each node's cell under the squares (their overlaps summed:
    about 1 inside a flow, whose columns' areas ``V/h`` tile it), and ``out``
    the mean height of the squares over that part: the depth of the flow
    where it is, rather than its volume spread over the whole cell. Cells
    covered by less than ``min_cover`` read 0. With ``min_cover = 1/2`` a
    cell counts when the flow covers at least half of it, as a cell counts
    inside a mapped outline when its centre is (for a straight edge, the
    same thing): the rule of the affected area (docs/theory.md, "Affected
    area").

    Parameters
    ----------
    x, y, volume, h, active, grid_geometry
        The columns and the grid, as in :func:`scatter_footprints`.
    cover, out : ndarray of float
        Outputs: covered fraction of each cell, and depth (m) over it.
    min_cover : float, optional
        Smallest covered fraction at which a cell reads a depth.

    Examples
    --------
    A 2 m column covering 4 m2 on a grid of 2 m cells, at (1.5, 2): it
    covers 3/4 of the centre cell and 1/4 of its left neighbour; both read
    its height 2 m over the part covered, the neighbour is under the half:

    >>> import numpy as np
    >>> cov, d = np.zeros(9), np.zeros(9)
    >>> covered_depth(np.array([1.5]), np.array([2.0]), np.array([8.0]),
    ...               np.array([2.0]), np.ones(1, bool), cover=cov, out=d,
    ...               grid_geometry=(0.0, 0.0, 2.0, 3, 3))
    >>> cov.reshape(3, 3)[1].tolist(), d.reshape(3, 3)[1].tolist()
    ([0.25, 0.75, 0.0], [0.0, 2.0, 0.0])
    """
    x0, y0, dx, nrows, ncols = grid_geometry
    _covered_depth(
        x, y, volume, h, active, float(h_min), float(max_side), float(min_cover),
        x0, y0, dx, nrows, ncols, cover, out,
    )  # fmt: skip


@njit(cache=True)
def _scatter_volume(x, y, volume, active, x0, y0, dx, nrows, ncols, out):
    out[:] = 0.0
    inv_area = 1.0 / (dx * dx)
    for i in range(x.shape[0]):
        if not active[i]:
            continue
        fx = (x[i] - x0) / dx
        fy = (y[i] - y0) / dx
        c = min(max(int(fx), 0), ncols - 2)
        r = min(max(int(fy), 0), nrows - 2)
        tx = min(max(fx - c, 0.0), 1.0)
        ty = min(max(fy - r, 0.0), 1.0)
        k = r * ncols + c
        v = volume[i] * inv_area
        out[k] += v * (1.0 - tx) * (1.0 - ty)
        out[k + 1] += v * tx * (1.0 - ty)
        out[k + ncols] += v * (1.0 - tx) * ty
        out[k + ncols + 1] += v * tx * ty


@njit(cache=True)
def _outflow(status, volume, code):
    n = 0
    v = 0.0
    for i in range(status.shape[0]):
        if status[i] == code:
            n += 1
            v += volume[i]
    return n, v


def count_status(status, volume, code):
    """Number and total volume of the particles with ``status == code``.

    Examples
    --------
    >>> import numpy as np
    >>> count_status(np.array([0, 1, 1]), np.array([5.0, 2.0, 3.0]), 1)
    (2, 5.0)
    """
    n, v = _outflow(status, volume, code)
    return int(n), float(v)


def scatter_volume(x, y, volume, active, *, grid_geometry, out=None):
    """Depth at node (m) of the volume of active particles.

    Examples
    --------
    >>> import numpy as np
    >>> d = scatter_volume(np.array([0.25]), np.array([0.0]), np.array([4.0]),
    ...                    np.array([True]), grid_geometry=(0.0, 0.0, 1.0, 2, 2))
    >>> d.tolist()
    [3.0, 1.0, 0.0, 0.0]
    """
    x0, y0, dx, nrows, ncols = grid_geometry
    if out is None:
        out = np.zeros(nrows * ncols)
    _scatter_volume(x, y, volume, active, x0, y0, dx, nrows, ncols, out)
    return out


@njit(cache=True)
def _update_maxima(
    depth, vx, vy, node, active, affected_depth, max_depth, max_speed, affected,
    k_lo, k_hi,
):  # fmt: skip
    for k in range(k_lo, k_hi):
        if depth[k] > max_depth[k]:
            max_depth[k] = depth[k]
        if max_depth[k] >= affected_depth:
            affected[k] = 1
    for i in range(vx.shape[0]):
        if not active[i]:
            continue
        k = node[i]
        if k < 0:
            continue
        s = math.sqrt(vx[i] * vx[i] + vy[i] * vy[i])
        if s > max_speed[k]:
            max_speed[k] = s


def update_maxima(
    depth, vx, vy, node, active, *, affected_depth, max_depth, max_speed, affected,
    rows=None, ncols=None,
):  # fmt: skip
    """Fold the current state into the running maxima, in place.

    ``max_depth`` takes the node-wise maximum of ``depth``, and a node is
    ``affected`` once its maximum depth reaches ``affected_depth`` (m), so
    the two rasters agree by construction. The nearest node of every active
    particle takes its speed into ``max_speed``. With ``rows=(first, last)``
    and ``ncols``, only the nodes of those rows are visited for the depth
    (``depth`` must be zero elsewhere, as after :func:`scatter_footprints`,
    whose return value they are): the result is the same.

    Examples
    --------
    >>> import numpy as np
    >>> md, ms, af = np.zeros(3), np.zeros(3), np.zeros(3, np.uint8)
    >>> update_maxima(np.array([0.05, 2.0, 0.0]), np.array([3.0]),
    ...               np.array([4.0]), np.array([2]), np.array([True]),
    ...               affected_depth=0.1, max_depth=md, max_speed=ms, affected=af)
    >>> md.tolist(), ms.tolist(), af.tolist()
    ([0.05, 2.0, 0.0], [0.0, 0.0, 5.0], [0, 1, 0])
    """
    k_lo, k_hi = 0, depth.shape[0]
    if rows is not None:
        k_lo = max(0, int(rows[0]) * ncols)
        k_hi = min(depth.shape[0], max(k_lo, (int(rows[1]) + 1) * ncols))
    _update_maxima(
        depth,
        vx,
        vy,
        node,
        active,
        float(affected_depth),
        max_depth,
        max_speed,
        affected,
        k_lo,
        k_hi,
    )


@njit(cache=True)
def _mark_footprints(node, source, active, last_source, codes, count, n_nodes):
    for i in range(node.shape[0]):
        if not active[i]:
            continue
        k = node[i]
        s = source[i]
        if k < 0 or s < 0:
            continue
        if last_source[k] != s:
            last_source[k] = s
            codes[count] = s * n_nodes + k
            count += 1
    return count


def mark_footprints(node, source, active, *, last_source, codes, count):
    """Append ``source * n_nodes + node`` codes for nodes newly reached.

    ``last_source`` (one entry per node) remembers the source last recorded at
    each node, so a code is written only when a different source arrives.
    ``codes`` must have room for ``len(node)`` more entries; the caller
    deduplicates it (``np.unique``) when it fills.

    Returns
    -------
    int
        The new number of codes.

    Examples
    --------
    >>> import numpy as np
    >>> last = np.full(4, -1, np.int64); codes = np.zeros(8, np.int64)
    >>> c = mark_footprints(np.array([1, 1, 3]), np.array([0, 0, 1]),
    ...                     np.ones(3, bool), last_source=last, codes=codes, count=0)
    >>> codes[:c].tolist()
    [1, 7]
    """
    return _mark_footprints(
        node, source, active, last_source, codes, count, last_source.shape[0]
    )
