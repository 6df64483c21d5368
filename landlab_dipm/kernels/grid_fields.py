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
from collections import namedtuple

import numpy as np
from numba import njit

__all__ = [
    "HELD_QUANTUM",
    "HeldLayer",
    "clear_held",
    "count_status",
    "covered_depth",
    "held_layer",
    "hold_footprints",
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
def _column_square(volume, h, h_min, max_side, dx):
    """Side (cell units) of a column's square, the depth ``v`` it gives a
    cell per unit of overlap (m) and its height over the square (m)."""
    side = _side(volume, h, h_min, max_side, dx)
    inv_area = 1.0 / (dx * dx)
    v = volume * inv_area / (side * side)
    height = volume / (side * side * dx * dx)
    return side, v, height


@njit(cache=True, inline="always")
def _square_cells(x, y, side, x0, y0, dx, nrows, ncols):
    """Centre ``(fx, fy)`` and half side (cell units) of a column's square,
    and the range of node cells it may overlap: ``c0..c1``, ``r0..r1``."""
    half = 0.5 * side
    fx = (x - x0) / dx
    fy = (y - y0) / dx
    # int() truncates where floor would round down, which differs only
    # below 0, where both are clamped to 0 (and int is the cheaper)
    c0 = min(max(int(fx - half + 0.5), 0), ncols - 1)
    c1 = min(max(int(fx + half + 0.5), 0), ncols - 1)
    r0 = min(max(int(fy - half + 0.5), 0), nrows - 1)
    r1 = min(max(int(fy + half + 0.5), 0), nrows - 1)
    return fx, fy, half, c0, c1, r0, r1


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
    fx, fy, half, c0, c1, r0, r1 = _square_cells(x, y, side, x0, y0, dx, nrows, ncols)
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
def _spread_columns(
    x, y, volume, h, take, skip, vx, vy, rest_speed2, h_min, max_side,
    x0, y0, dx, nrows, ncols, depth, deposit, cover, covered, written, n_written,
):  # fmt: skip
    # Add the squares of the columns in take (and not in skip, when given) to
    # the raw sums: covered holds the overlap times the height, not yet
    # divided by the cover.
    with_deposit = deposit.shape[0] > 0
    with_skip = skip.shape[0] > 0
    for i in range(x.shape[0]):
        if not take[i] or (with_skip and skip[i]):
            continue
        side, v, height = _column_square(volume[i], h[i], h_min, max_side, dx)
        at_rest = with_deposit and vx[i] * vx[i] + vy[i] * vy[i] < rest_speed2
        n_written = _spread_square(
            x[i], y[i], side, v, height, at_rest, x0, y0, dx, nrows, ncols,
            depth, deposit, cover, covered, written, n_written,
        )  # fmt: skip
    return n_written


#: Quantum of the held layer's sums (2**-40: 9.1e-13 m of depth, of
#: covered fraction, of metres times fraction): fixed-point sums are exact
#: and do not depend on the order of the columns, so a column is taken out
#: of them as exactly as it was put in.
HELD_QUANTUM = 2.0**-40


@njit(cache=True, inline="always")
def _quanta(value):
    """Fixed-point ``value`` (>= 0) in :data:`HELD_QUANTUM` units, at least
    one for any positive value (a node a square reaches never sums to 0)."""
    q = np.int64(value * 1099511627776.0 + 0.5)  # 2**40
    if q == 0 and value > 0.0:
        q = np.int64(1)
    return q


@njit(cache=True)
def _hold_columns(
    x, y, volume, h, take, sign, vx, vy, rest_speed2, h_min, max_side,
    x0, y0, dx, nrows, ncols, depth, deposit, cover, covered, count, written,
    n_written,
):  # fmt: skip
    # Add (sign 1) or take out (sign -1) the squares of the columns in take,
    # cell by cell as _spread_square spreads them, to the fixed-point sums;
    # count the squares at each node and keep written listing the nodes
    # with at least one.
    removed = False
    for i in range(x.shape[0]):
        if not take[i]:
            continue
        side, v, height = _column_square(volume[i], h[i], h_min, max_side, dx)
        at_rest = vx[i] * vx[i] + vy[i] * vy[i] < rest_speed2
        fx, fy, half, c0, c1, r0, r1 = _square_cells(
            x[i], y[i], side, x0, y0, dx, nrows, ncols
        )
        for r in range(r0, r1 + 1):
            wy = _overlap(fy - half, fy + half, r, nrows)
            if wy == 0.0:
                continue
            for c in range(c0, c1 + 1):
                wx = _overlap(fx - half, fx + half, c, ncols)
                a = wy * wx
                if a == 0.0:
                    continue
                k = r * ncols + c
                qd = sign * _quanta(v * wy * wx)
                depth[k] += qd
                if at_rest:
                    deposit[k] += qd
                cover[k] += sign * _quanta(a)
                covered[k] += sign * _quanta(a * height)
                if sign > 0 and count[k] == 0:
                    written[n_written] = k
                    n_written += 1
                count[k] += sign
                removed = removed or count[k] == 0
    if removed:  # close up the list over the nodes no square reaches now
        m = 0
        for j in range(n_written):
            k = written[j]
            if count[k] > 0:
                written[m] = k
                m += 1
        n_written = m
    return n_written


@njit(cache=True)
def _scatter_footprints(
    x, y, volume, h, active, held, vx, vy, rest_speed2, h_min, max_side, min_cover,
    x0, y0, dx, nrows, ncols, depth, deposit, cover, covered, written, n_written,
    held_depth, held_deposit, held_cover, held_covered, held_written, n_held,
):  # fmt: skip
    # The arrays are zero except at the n_written nodes listed in written
    # (by the previous call): zero those, start from the held layer's sums,
    # add the other columns, return the new count.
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
    n_written = 0
    for j in range(n_held):
        k = held_written[j]
        depth[k] = held_depth[k] * HELD_QUANTUM
        if with_deposit:
            deposit[k] = held_deposit[k] * HELD_QUANTUM
        cover[k] = held_cover[k] * HELD_QUANTUM
        covered[k] = held_covered[k] * HELD_QUANTUM
        written[n_written] = k
        n_written += 1
    n_written = _spread_columns(
        x, y, volume, h, active, held, vx, vy, rest_speed2, h_min, max_side,
        x0, y0, dx, nrows, ncols, depth, deposit, cover, covered, written, n_written,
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


#: The squares of columns held still, summed once and reused by every
#: :func:`scatter_footprints` until one of them moves (:func:`hold_footprints`):
#: fixed-point sums (:data:`HELD_QUANTUM` units, int64) of ``depth``,
#: ``deposit``, ``cover`` and ``covered`` (the overlap times the height)
#: at node, ``count``, the squares reaching each node, and ``written``, the
#: nodes with at least one (as many as the layer's count); 40 B per node.
HeldLayer = namedtuple("HeldLayer", "depth deposit cover covered count written")


def held_layer(n_nodes):
    """An empty :data:`HeldLayer` for a grid of ``n_nodes`` nodes (count 0)."""
    sums = (np.zeros(n_nodes, dtype=np.int64) for _ in range(4))
    return HeldLayer(
        *sums, np.zeros(n_nodes, dtype=np.int32), np.empty(n_nodes, dtype=np.int32)
    )


def hold_footprints(
    x, y, volume, h, take, *, grid_geometry, layer, n_held, vx, vy,
    rest_speed=0.0, h_min=1e-3, max_side=math.inf, release=False,
):  # fmt: skip
    """Put the squares of the columns ``take`` into a held layer, or take
    them out (``release``), in place.

    The columns are spread as :func:`scatter_footprints` spreads them (the
    deposit of those slower than ``rest_speed`` included), into fixed-point
    sums: a later :func:`scatter_footprints` given ``held`` starts from them
    instead of spreading those columns again, and a column released with
    the position, volume, height and velocity it was held with leaves the
    sums exactly as they were without it.

    Parameters
    ----------
    x, y, volume, h, vx, vy : ndarray of float
        The columns, as in :func:`scatter_footprints`.
    take : ndarray of bool
        Columns to hold (none of them held yet) or to release (all held).
    layer : HeldLayer
    n_held : int
        The layer's count (0 for an empty one).
    release : bool

    Returns
    -------
    int
        The layer's new count.

    Examples
    --------
    >>> import numpy as np
    >>> layer = held_layer(9)
    >>> x, y, v, hh = (np.array([a, b]) for a, b in
    ...                ((2.0, 2.7), (2.0, 1.9), (8.0, 3.0), (2.0, 1.5)))
    >>> still = np.zeros(2)
    >>> kw = dict(grid_geometry=(0.0, 0.0, 2.0, 3, 3), layer=layer, vx=still,
    ...           vy=still, rest_speed=0.01)
    >>> n = hold_footprints(x, y, v, hh, np.array([True, True]), n_held=0, **kw)
    >>> n = hold_footprints(x, y, v, hh, np.array([False, True]), n_held=n,
    ...                     release=True, **kw)
    >>> n, (layer.depth * HELD_QUANTUM).reshape(3, 3)[1].tolist()
    (1, [0.0, 2.0, 0.0])
    """
    x0, y0, dx, nrows, ncols = grid_geometry
    return int(
        _hold_columns(
            x, y, volume, h, take, -1 if release else 1, vx, vy,
            float(rest_speed) ** 2, float(h_min), float(max_side),
            x0, y0, dx, nrows, ncols, *layer, int(n_held),
        )
    )  # fmt: skip


def clear_held(layer, n_held):
    """Empty a held layer in place (its listed nodes zeroed); returns 0."""
    nodes = layer.written[: int(n_held)]
    for a in layer[:5]:
        a[nodes] = 0
    return 0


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
    held=None,
    layer=None,
    n_held=0,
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
    held : ndarray of bool, optional
        Columns already summed in ``layer`` (:func:`hold_footprints`, with
        ``n_held`` its count): they are not spread again, the layer's sums
        are taken instead. The outputs equal those of spreading every
        column to within :data:`HELD_QUANTUM` per square reaching a node
        (the fixed point's rounding). Needs ``cover``.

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

    The same column held in a layer, a second one spread on top of it:

    >>> geom = (0.0, 0.0, 2.0, 3, 3)
    >>> x, y = np.array([2.0, 3.0]), np.array([2.0, 2.0])
    >>> v, hh, still = np.array([8.0, 8.0]), np.array([2.0, 2.0]), np.zeros(2)
    >>> layer = held_layer(9)
    >>> held = np.array([True, False])
    >>> n = hold_footprints(x, y, v, hh, held, grid_geometry=geom, layer=layer,
    ...                     n_held=0, vx=still, vy=still)
    >>> cover, over = np.zeros(9), np.zeros(9)
    >>> _ = scatter_footprints(x, y, v, hh, np.ones(2, bool), grid_geometry=geom,
    ...                        depth=depth, cover=cover, covered=over,
    ...                        held=held, layer=layer, n_held=n)
    >>> depth.reshape(3, 3)[1].tolist()
    [0.0, 3.0, 1.0]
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
    if (held is None) != (layer is None):
        raise ValueError("scatter_footprints: give both held and layer, or neither")
    if held is None:
        held = np.zeros(0, dtype=np.bool_)
        layer = held_layer(0)
        n_held = 0
    elif cover.shape[0] == 0:
        raise ValueError("scatter_footprints: a held layer needs cover and covered")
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
            x, y, volume, h, active, held, vx, vy,
            float(rest_speed) ** 2, float(h_min), float(max_side), float(min_cover),
            x0, y0, dx, nrows, ncols, depth, deposit, cover, covered,
            written, int(n_written), *layer[:4], layer.written, int(n_held),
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
