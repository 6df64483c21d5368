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
    x, y, side, v, height, at_rest, x0, y0, dx, nrows, ncols,
    depth, deposit, cover, covered, written, n_written,
):  # fmt: skip
    """Add a square of ``side`` (cell units) centred on ``(x, y)`` to the cells.

    Every node cell it overlaps, by ``wx`` along x and ``wy`` along y (cell
    units, :func:`_overlap`), gets ``v * wy * wx`` added to ``depth`` (and to
    ``deposit`` if ``at_rest``), and, when ``cover`` is not empty, the
    overlap ``wy * wx`` to ``cover`` and that times ``height`` to
    ``covered``. A node given something for the first time since the arrays
    were cleared is appended to ``written``; returns the new count.
    """
    half = 0.5 * side
    fx = (x - x0) / dx
    fy = (y - y0) / dx
    # int() truncates where floor would round down, which differs only
    # below 0, where both are clamped to 0 (and int is the cheaper)
    c0 = min(max(int(fx - half + 0.5), 0), ncols - 1)
    c1 = min(max(int(fx + half + 0.5), 0), ncols - 1)
    r0 = min(max(int(fy - half + 0.5), 0), nrows - 1)
    r1 = min(max(int(fy + half + 0.5), 0), nrows - 1)
    with_cover = cover.shape[0] > 0
    for r in range(r0, r1 + 1):
        wy = _overlap(fy - half, fy + half, r, nrows)
        if wy == 0.0:
            continue
        for c in range(c0, c1 + 1):
            wx = _overlap(fx - half, fx + half, c, ncols)
            k = r * ncols + c
            w = v * wy * wx
            if with_cover:
                a = wy * wx
                if a == 0.0:
                    continue
                if cover[k] == 0.0:  # (cover only grows: > 0 once given)
                    written[n_written] = k
                    n_written += 1
                cover[k] += a
                covered[k] += a * height
            elif w == 0.0:
                continue
            elif depth[k] == 0.0:
                written[n_written] = k
                n_written += 1
            depth[k] += w
            if at_rest:
                deposit[k] += w
    return n_written


@njit(cache=True)
def _scatter_footprints(
    x, y, volume, h, active, vx, vy, rest_speed2, h_min, max_side, min_cover,
    x0, y0, dx, nrows, ncols, depth, deposit, cover, covered, written, n_written,
):  # fmt: skip
    # The arrays are zero except at the n_written nodes listed in written
    # (by the previous call): zero those, refill, return the new count.
    with_deposit = deposit.shape[0] > 0
    with_cover = cover.shape[0] > 0
    for j in range(n_written):
        k = written[j]
        depth[k] = 0.0
        if with_deposit:
            deposit[k] = 0.0
        if with_cover:
            cover[k] = 0.0
            covered[k] = 0.0
    inv_area = 1.0 / (dx * dx)
    n_written = 0
    for i in range(x.shape[0]):
        if not active[i]:
            continue
        side = _side(volume[i], h[i], h_min, max_side, dx)
        v = volume[i] * inv_area / (side * side)
        height = volume[i] / (side * side * dx * dx)
        at_rest = with_deposit and vx[i] * vx[i] + vy[i] * vy[i] < rest_speed2
        n_written = _spread_square(
            x[i], y[i], side, v, height, at_rest, x0, y0, dx, nrows, ncols,
            depth, deposit, cover, covered, written, n_written,
        )  # fmt: skip
    # the depth over the part covered (zero where less than min_cover is)
    if with_cover:
        for j in range(n_written):
            k = written[j]
            if cover[k] >= min_cover:
                covered[k] /= cover[k]
            else:
                covered[k] = 0.0
    return n_written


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
    cover=None,
    covered=None,
    min_cover=0.5,
    h_min=1e-3,
    max_side=math.inf,
    written=None,
    n_written=None,
):
    """Depth at node of columns spread over the area they cover, in place.

    Column ``i`` covers the square of side ``sqrt(V_i / h_i)`` (``h_i``
    floored at ``h_min``, the side capped at ``max_side``) centred on it.
    The same pass gives, when asked, what :func:`covered_depth` gives.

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
    cover, covered : ndarray of float, optional
        Outputs, both or neither: the covered fraction of each cell and the
        depth of the flow over that part, as in :func:`covered_depth` (with
        ``min_cover``).
    written : ndarray of int64, optional
        One entry per node: on return its first entries (as many as this
        function returns) list the nodes the columns reached, in no
        particular order. Passed back with ``n_written``, the count the
        previous call returned, it states that the outputs are zero at every
        other node, and only those nodes are cleared (the cost follows the
        flow, not the grid). Without it every node is cleared.

    Returns
    -------
    int
        The number of nodes written (listed in ``written``).

    Examples
    --------
    A 2 m column covering 4 m2 centred on the corner of four 2 m cells puts
    a quarter of its 8 m3 in each (0.5 m deep); centred on a node, all of it:

    >>> import numpy as np
    >>> depth = np.zeros(9)
    >>> one = np.ones(1, bool)
    >>> written = np.zeros(9, np.int64)
    >>> scatter_footprints(np.array([1.0]), np.array([1.0]), np.array([8.0]),
    ...                    np.array([2.0]), one, depth=depth, written=written,
    ...                    grid_geometry=(0.0, 0.0, 2.0, 3, 3))
    4
    >>> depth.reshape(3, 3).tolist()
    [[0.5, 0.5, 0.0], [0.5, 0.5, 0.0], [0.0, 0.0, 0.0]]
    >>> scatter_footprints(np.array([2.0]), np.array([2.0]), np.array([8.0]),
    ...                    np.array([2.0]), one, depth=depth, written=written,
    ...                    n_written=4, grid_geometry=(0.0, 0.0, 2.0, 3, 3))
    1
    >>> depth.reshape(3, 3).tolist(), written[:1].tolist()
    ([[0.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 0.0]], [4])
    """
    x0, y0, dx, nrows, ncols = grid_geometry
    if deposit is None:
        deposit = np.zeros(0)
        vx = vy = x
    elif vx is None or vy is None:
        raise ValueError("scatter_footprints: deposit needs vx and vy")
    if (cover is None) != (covered is None):
        raise ValueError("scatter_footprints: give both cover and covered, or neither")
    if cover is None:
        cover = covered = np.zeros(0)
    if n_written is not None and written is None:
        raise ValueError("scatter_footprints: n_written needs written")
    if written is None:
        written = np.empty(depth.shape[0], dtype=np.int64)
    if written.shape[0] < depth.shape[0]:
        raise ValueError("scatter_footprints: written needs one entry per node")
    if n_written is None:  # every node may hold something: clear them all
        for a in (depth, deposit, cover, covered):
            a[:] = 0.0
        n_written = 0
    return int(
        _scatter_footprints(
            x, y, volume, h, active, vx, vy,
            float(rest_speed) ** 2, float(h_min), float(max_side), float(min_cover),
            x0, y0, dx, nrows, ncols, depth, deposit, cover, covered,
            written, int(n_written),
        )
    )  # fmt: skip


def covered_depth(
    x, y, volume, h, active, *, grid_geometry, cover, out,
    min_cover=0.5, h_min=1e-3, max_side=math.inf,
):  # fmt: skip
    """Depth of the flow over the part of each cell it covers, in place.

    Column ``i`` covers the square of side ``sqrt(V_i / h_i)`` centred on it,
    as in :func:`scatter_footprints` (same floor and cap; the component takes
    both from that one pass). ``cover`` is the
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
    scatter_footprints(
        x, y, volume, h, active, grid_geometry=grid_geometry,
        depth=np.zeros(out.shape[0]), cover=cover, covered=out,
        min_cover=min_cover, h_min=h_min, max_side=max_side,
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
    nodes, n_nodes,
):  # fmt: skip
    for j in range(n_nodes):
        k = nodes[j] if nodes.shape[0] > 0 else j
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
    nodes=None,
):  # fmt: skip
    """Fold the current state into the running maxima, in place.

    ``max_depth`` takes the node-wise maximum of ``depth``, and a node is
    ``affected`` once its maximum depth reaches ``affected_depth`` (m, > 0),
    so the two rasters agree by construction. The nearest node of every
    active particle takes its speed into ``max_speed``. With ``nodes`` (the
    nodes :func:`scatter_footprints` wrote, ``depth`` being zero at every
    other), only those are visited for the depth: the result is the same.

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
    if nodes is None:
        nodes = np.zeros(0, dtype=np.int64)
        count = depth.shape[0]
    else:
        count = nodes.shape[0]
    _update_maxima(
        depth, vx, vy, node, active, float(affected_depth), max_depth, max_speed,
        affected, nodes, count,
    )  # fmt: skip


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
