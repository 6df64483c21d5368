"""Half neighbour list (Verlet list with a skin) and its chunk layout.

Every pair of columns closer than ``radius = d_lim + skin`` is listed once,
under the smaller of its two indices (Newton's third law: the pair force is
evaluated once and given to both, see
:func:`~landlab_dipm.kernels.interaction.pair_interaction`). The list is
stored compressed: the partners of particle ``i`` are
``nbr[start[i]:start[i + 1]]``, all larger than ``i``.

A list built with a skin stays valid while no pair has closed in by more
than the skin: the component rebuilds it (and puts the particles in cell
order then, not every step) once :func:`list_still_valid` says it may have
missed a pair. That test bounds the change of a pair's separation block by
block (:func:`displacement_blocks`), so a mass that slides as a whole keeps
its list, and so do failures sliding apart, each as a whole.
:func:`relative_displacement` is the single bound over all particles (the
half-diagonal of the box of all displacements: the change of a pair's
separation is at most twice it).

The particles are cut into fixed chunks of consecutive indices (their number
depends on the particle count only, never on the thread count). A chunk
writes the forces of its own particles directly and those it gives to
particles beyond its end into a halo buffer of its own; the halos are then
added in chunk order. The sums are therefore the same on any number of
threads, to the last bit.
"""

import math
from collections import namedtuple

import numpy as np
from numba import njit, prange

from ._config import FASTMATH
from .cell_list import bounding_box

__all__ = [
    "PairList",
    "CHUNK_SIZE",
    "build_pair_list",
    "dormant_pairs",
    "DisplacementBlocks",
    "displacement_blocks",
    "list_still_valid",
    "relative_displacement",
    "resting_columns",
]

#: Target number of particles per chunk of the pair loop.
CHUNK_SIZE = 8192

#: ``start, nbr`` (the compressed half list), ``bounds`` (chunk ``b`` is
#: particles ``bounds[b]:bounds[b + 1]``), ``halo_end`` (its pairs reach
#: particles up to ``halo_end[b] - 1``) and ``halo_off`` (where its halo
#: starts in the halo buffers, ``halo_off[-1]`` their length).
PairList = namedtuple("PairList", "start nbr bounds halo_end halo_off")


#: Particles per block of the list build: block ``b`` writes the partners of
#: its particles into its own stretch of ``nbr`` (sized in proportion to the
#: block), so the blocks scan in parallel, each once.
SCAN_BLOCK = 1024


@njit(cache=True, inline="always")
def _window(c, ncx, ncy, kx, ky):
    # row of cell c, and the columns and rows of cells its search covers
    cy = c // ncx
    cx = c - cy * ncx
    return (
        cy,
        max(cx - kx, 0),
        min(cx + kx, ncx - 1),
        max(cy - ky, 0),
        min(cy + ky, ncy - 1),
    )


@njit(cache=True, parallel=True, fastmath=FASTMATH)
def _scan_pairs(
    x, y, cell_of, cell_start, order, has_order, ncx, ncy, kx, ky, radius2,
    skip, live_cum, block_off, start, nbr, used,
):  # fmt: skip
    # One scan: block b writes the partners of its particles at
    # nbr[block_off[b]:block_off[b + 1]] (what does not fit is counted, not
    # written), their counts into start[i + 1] and its total into used[b].
    # With the particles in cell order (has_order False) only the rows from
    # the particle's own up are scanned, and its own row from the next
    # particle on. Pairs of two skipped particles are left out (skip empty:
    # none is); a skipped particle none of whose candidates is unskipped
    # (live_cum[k]: unskipped particles before k, in cell order) is not
    # scanned at all.
    n = x.shape[0]
    nblocks = block_off.shape[0] - 1
    pruning = skip.shape[0] > 0
    row_skip = pruning and not has_order
    for b in prange(nblocks):
        pos = block_off[b]
        end = block_off[b + 1]
        for i in range(b * n // nblocks, (b + 1) * n // nblocks):
            c = cell_of[i]
            if c < 0:
                start[i + 1] = 0
                continue
            cy, c_lo, c_hi, row_lo, row_hi = _window(c, ncx, ncy, kx, ky)
            if not has_order:
                row_lo = cy
            xi = x[i]
            yi = y[i]
            skip_i = pruning and skip[i]
            if skip_i and row_skip:
                live = 0
                for row in range(row_lo, row_hi + 1):
                    lo = cell_start[row * ncx + c_lo]
                    hi = cell_start[row * ncx + c_hi + 1]
                    if row == cy:
                        lo = i + 1
                    if hi > lo:
                        live += live_cum[hi] - live_cum[lo]
                if live == 0:
                    start[i + 1] = 0
                    continue
            count = 0
            for row in range(row_lo, row_hi + 1):
                lo = cell_start[row * ncx + c_lo]
                hi = cell_start[row * ncx + c_hi + 1]
                if not has_order and row == cy:
                    lo = i + 1
                for k in range(lo, hi):
                    j = order[k] if has_order else k
                    if j <= i:
                        continue
                    if skip_i and skip[j]:
                        continue
                    dx = xi - x[j]
                    dy = yi - y[j]
                    if dx * dx + dy * dy < radius2:
                        if pos < end:
                            nbr[pos] = j
                        pos += 1
                        count += 1
            start[i + 1] = count
        used[b] = pos - block_off[b]


@njit(cache=True)
def _close_gaps(block_off, used, nbr):
    # moves each block's partners down to follow the previous block's (in
    # block order; a block never moves up: the totals before it are at most
    # the room before it)
    dst = 0
    for b in range(block_off.shape[0] - 1):
        src = block_off[b]
        if dst != src:
            for k in range(used[b]):
                nbr[dst + k] = nbr[src + k]
        dst += used[b]


@njit(cache=True)
def _prefix(start):
    start[0] = 0
    for i in range(1, start.shape[0]):
        start[i] += start[i - 1]


@njit(cache=True, parallel=True)
def _halo_layout(start, nbr, bounds, halo_end):
    for b in prange(bounds.shape[0] - 1):
        hi = bounds[b + 1]
        end = hi
        for k in range(start[bounds[b]], start[hi]):
            if nbr[k] + 1 > end:
                end = nbr[k] + 1
        halo_end[b] = end


def chunk_bounds(n, chunk_size=CHUNK_SIZE):
    """Chunk edges of ``n`` particles: a function of ``n`` alone.

    Examples
    --------
    >>> chunk_bounds(20000).tolist()
    [0, 6666, 13333, 20000]
    """
    nchunks = max(1, -(-n // chunk_size))
    return (np.arange(nchunks + 1, dtype=np.int64) * n) // nchunks


def build_pair_list(x, y, *, cells, radius, skip=None, chunk_size=CHUNK_SIZE, out=None):
    """Half list of the pairs closer than ``radius``, and its chunk layout.

    Parameters
    ----------
    x, y : ndarray of float
        Positions (m).
    cells : tuple
        ``(cell_of, cell_start, order, ncx, ncy[, kx, ky])`` as for
        :func:`~landlab_dipm.kernels.interaction.pair_interaction`; cells at
        least ``radius / kx`` wide and ``radius / ky`` high. ``order=None``:
        the particles are stored in cell order (the fast path, cut into
        chunks of about ``chunk_size``); with an ``order`` the list is one
        chunk.
    radius : float
        List radius (m): ``d_lim`` plus the skin.
    skip : ndarray of bool, optional
        Particles whose pairs with one another are left out (columns held
        at rest: their forces on each other are not needed until one of
        them is woken, and then :func:`dormant_pairs` lists them).
    out : PairList, optional
        A previous list whose arrays are reused when large enough.

    Returns
    -------
    PairList

    Examples
    --------
    >>> import numpy as np
    >>> from landlab_dipm.kernels.cell_list import bin_particles, build_cell_list
    >>> x = np.array([0.0, 1.0, 5.0, 1.5]); y = np.zeros(4)
    >>> cell_of = bin_particles(x, y, np.ones(4, bool), origin=(0.0, 0.0),
    ...                         cell_size=2.0, shape=(1, 3))
    >>> start, order = build_cell_list(cell_of, 3)
    >>> pl = build_pair_list(x, y, cells=(cell_of, start, order, 3, 1),
    ...                      radius=2.0)
    >>> [pl.nbr[pl.start[i]:pl.start[i + 1]].tolist() for i in range(4)]
    [[1, 3], [3], [], []]
    """
    n = x.shape[0]
    cell_of, cell_start, order, ncx, ncy = cells[:5]
    kx, ky = cells[5:] if len(cells) == 7 else (1, 1)
    has_order = order is not None
    if not has_order:
        order = np.empty(0, dtype=np.int64)
        bounds = chunk_bounds(n, chunk_size)
    else:
        bounds = np.array([0, n], dtype=np.int64)
    start = out.start if out is not None and out.start.shape[0] == n + 1 else None
    if start is None:
        start = np.zeros(n + 1, dtype=np.int64)
    r2 = float(radius) ** 2
    nblocks = max(1, -(-n // SCAN_BLOCK))
    used = np.zeros(nblocks, dtype=np.int64)
    # Each block has room for as many partners per particle as the list's
    # array holds per particle (16 the first time); if a block finds more,
    # the array grows to a quarter more than the densest block's and the
    # scan runs again (so the room follows the flow's densest part, and a
    # second scan is rare).
    nbr = out.nbr if out is not None else np.empty(16 * n + 16, dtype=np.int32)
    share = np.arange(nblocks + 1, dtype=np.int64) * n // nblocks
    if skip is None:
        skip = np.zeros(0, dtype=np.bool_)
        live_cum = np.zeros(0, dtype=np.int64)
    else:
        live_cum = np.zeros(n + 1, dtype=np.int64)
        np.cumsum(~skip, out=live_cum[1:])
    for _ in range(2):
        block_off = share * (nbr.shape[0] // max(n, 1))
        _scan_pairs(
            x, y, cell_of, cell_start, order, has_order, ncx, ncy, kx, ky, r2,
            skip, live_cum, block_off, start, nbr, used,
        )  # fmt: skip
        if np.all(used <= np.diff(block_off)):
            break
        per = int(np.max(used / np.maximum(np.diff(share), 1))) + 1
        nbr = np.empty(n * (per + per // 4) + 16, dtype=np.int32)
    else:
        raise RuntimeError(
            "build_pair_list: the list outgrew the room it was sized for"
        )
    _close_gaps(block_off, used, nbr)
    _prefix(start)
    halo_end = np.empty(bounds.shape[0] - 1, dtype=np.int64)
    _halo_layout(start, nbr, bounds, halo_end)
    halo_off = np.zeros(bounds.shape[0], dtype=np.int64)
    np.cumsum(halo_end - bounds[1:], out=halo_off[1:])
    return PairList(start, nbr, bounds, halo_end, halo_off)


@njit(cache=True)
def _dormant_scan(
    take, x, y, cell_of, cell_start, ncx, ncy, kx, ky, radius2, skip, listed,
    pair_a, pair_b, n_pairs, write,
):  # fmt: skip
    # The pairs of two skipped particles that the list left out and that
    # include a particle of take not yet listed (each pair once: a partner
    # already listed has listed it). Counts them from n_pairs on; writes
    # them (and marks the particles listed) only when write is set.
    pos = n_pairs
    for i in range(take.shape[0]):
        if not (take[i] and skip[i]) or listed[i] or cell_of[i] < 0:
            continue
        _, c_lo, c_hi, row_lo, row_hi = _window(cell_of[i], ncx, ncy, kx, ky)
        xi = x[i]
        yi = y[i]
        for row in range(row_lo, row_hi + 1):
            lo = cell_start[row * ncx + c_lo]
            hi = cell_start[row * ncx + c_hi + 1]
            for j in range(lo, hi):
                if j == i or not skip[j] or listed[j]:
                    continue
                dx = xi - x[j]
                dy = yi - y[j]
                if dx * dx + dy * dy < radius2:
                    if write:
                        pair_a[pos] = i
                        pair_b[pos] = j
                    pos += 1
        if write:
            listed[i] = True
    return pos


def dormant_pairs(take, x, y, *, cells, radius, skip, listed, out, n_pairs):
    """The pairs a list built with ``skip`` left out, for woken particles.

    A list built with :func:`build_pair_list` ``(skip=...)`` lacks the pairs
    of two skipped particles. Where one of them is to take part again
    (``take``: a held column woken), its left-out pairs are found here, on
    the cells of that build: skipped particles have not moved since, so
    the pairs are those the full list would hold. Each pair is listed once
    (``listed`` marks the particles whose pairs are listed); the lists grow
    as needed.

    Parameters
    ----------
    take : ndarray of bool
        Particles whose left-out pairs are wanted.
    x, y : ndarray of float
        Positions (m), in the cell order of the build.
    cells : tuple
        The ``cells`` the list was built from (particles in cell order).
    radius : float
        The list's radius (m).
    skip : ndarray of bool
        The ``skip`` of the build.
    listed : ndarray of bool
        In and out: particles whose left-out pairs are listed already
        (all False after a build).
    out : tuple of ndarray
        ``(a, b)``, int64 arrays holding ``n_pairs`` pairs so far.
    n_pairs : int

    Returns
    -------
    (a, b) : tuple of ndarray
        The arrays (new ones if they had to grow).
    n_pairs : int
        Pairs now listed.

    Examples
    --------
    Three columns in a row, the first two skipped (held): the list keeps
    only the pair (1, 2); once column 0 is woken, its pair with 1 is found:

    >>> import numpy as np
    >>> from landlab_dipm.kernels.cell_list import bin_particles, build_cell_list
    >>> x = np.array([0.0, 1.0, 2.0]); y = np.zeros(3); on = np.ones(3, bool)
    >>> cell_of = bin_particles(x, y, on, origin=(0.0, 0.0), cell_size=3.0,
    ...                         shape=(1, 1))
    >>> start, _ = build_cell_list(cell_of, 1)
    >>> cells = (cell_of, start, None, 1, 1)
    >>> held = np.array([True, True, False])
    >>> pl = build_pair_list(x, y, cells=cells, radius=1.5, skip=held)
    >>> [pl.nbr[pl.start[i]:pl.start[i + 1]].tolist() for i in range(3)]
    [[], [2], []]
    >>> none = np.zeros(0, np.int64)
    >>> (a, b), n = dormant_pairs(held & [True, False, False], x, y, cells=cells,
    ...     radius=1.5, skip=held, listed=np.zeros(3, bool), out=(none, none),
    ...     n_pairs=0)
    >>> a[:n].tolist(), b[:n].tolist()
    ([0], [1])
    """
    cell_of, cell_start, order, ncx, ncy = cells[:5]
    kx, ky = cells[5:] if len(cells) == 7 else (1, 1)
    if order is not None:
        raise ValueError("dormant_pairs: the particles must be in cell order")
    a, b = out
    args = (
        take, x, y, cell_of, cell_start, ncx, ncy, kx, ky, float(radius) ** 2,
        skip, listed,
    )  # fmt: skip
    need = _dormant_scan(*args, a, b, n_pairs, False)
    if need > a.shape[0]:
        size = need + need // 2 + 64
        a = np.concatenate([a[:n_pairs], np.empty(size - n_pairs, np.int64)])
        b = np.concatenate([b[:n_pairs], np.empty(size - n_pairs, np.int64)])
    n_pairs = _dormant_scan(*args, a, b, n_pairs, True)
    return (a, b), int(n_pairs)


@njit(cache=True, parallel=True)
def _displacement_box(x, y, x_ref, y_ref, active, bounds, box):
    for b in prange(bounds.shape[0] - 1):
        lo_x = np.inf
        hi_x = -np.inf
        lo_y = np.inf
        hi_y = -np.inf
        for i in range(bounds[b], bounds[b + 1]):
            if active[i]:
                dx = x[i] - x_ref[i]
                dy = y[i] - y_ref[i]
                lo_x = min(lo_x, dx)
                hi_x = max(hi_x, dx)
                lo_y = min(lo_y, dy)
                hi_y = max(hi_y, dy)
        box[b, 0] = lo_x
        box[b, 1] = hi_x
        box[b, 2] = lo_y
        box[b, 3] = hi_y


def relative_displacement(x, y, x_ref, y_ref, active, *, bounds=None):
    """Largest displacement since ``(x_ref, y_ref)`` relative to the drift.

    The half-diagonal of the box that holds every active particle's
    displacement: no particle has moved farther than this from the box
    centre, so no pair's separation has changed by more than twice it.

    Examples
    --------
    A mass sliding as a whole has not moved at all, relative to itself:

    >>> import numpy as np
    >>> x = np.array([0.0, 1.0]); y = np.zeros(2); on = np.ones(2, bool)
    >>> float(relative_displacement(x + 3.0, y, x, y, on))
    0.0
    >>> float(relative_displacement(x + [0.0, 0.6], y + [0.0, 0.8], x, y, on))
    0.5
    """
    if bounds is None:
        bounds = chunk_bounds(x.shape[0])
    box = np.empty((bounds.shape[0] - 1, 4))
    _displacement_box(x, y, x_ref, y_ref, active, bounds, box)
    wx = box[:, 1].max() - box[:, 0].min()
    wy = box[:, 3].max() - box[:, 2].min()
    if not (np.isfinite(wx) and np.isfinite(wy)):
        return 0.0
    return 0.5 * float(np.hypot(wx, wy))


@njit(cache=True, parallel=True)
def _still(vx, vy, active, rested, still):
    # still: at rest at the end of the last two steps (so it did not move in
    # the last one: the move of a step that stops a column is dt u / 2);
    # rested becomes "at rest now", for the next call.
    for i in prange(vx.shape[0]):
        z = vx[i] == 0.0 and vy[i] == 0.0
        still[i] = active[i] and z and rested[i]
        rested[i] = z


@njit(cache=True, parallel=True)
def _rest_forward(still, start, nbr, bounds, frozen):
    for b in prange(bounds.shape[0] - 1):
        for i in range(bounds[b], bounds[b + 1]):
            f = still[i]
            if f:
                for k in range(start[i], start[i + 1]):
                    if not still[nbr[k]]:
                        f = False
                        break
            frozen[i] = f


@njit(cache=True)
def _wake_backward(still, active, start, nbr, pair_a, pair_b, frozen):
    # a column that moved wakes the partners listed under it, and either
    # column of an extra pair wakes the other (serial: each write is a plain
    # store, none races)
    count = 0
    for i in range(still.shape[0]):
        if active[i] and not still[i]:
            for k in range(start[i], start[i + 1]):
                frozen[nbr[k]] = False
    for k in range(pair_a.shape[0]):
        a = pair_a[k]
        b = pair_b[k]
        if not still[a]:
            frozen[b] = False
        if not still[b]:
            frozen[a] = False
    for i in range(still.shape[0]):
        if frozen[i]:
            count += 1
    return count


def resting_columns(vx, vy, active, *, pairs, rested, extra=None, out=None):
    """Columns at rest whose every listed neighbour is at rest too.

    A column whose velocity was exactly zero at the end of the last two
    steps did not move in the last one (the move of a step is zero only for
    a column that starts it at rest and is held by the yield stress); if no
    column within the neighbour list's radius moved either, its pair forces
    and height are those it had, and the step will leave it at rest again
    (the yield stress held it against the same forces). Such a column can
    be skipped in every pass until a moving column enters its list.

    Parameters
    ----------
    vx, vy : ndarray of float
        Velocities after the last step.
    active : ndarray of bool
    pairs : PairList
        The current neighbour list.
    rested : ndarray of bool
        In: which columns were at rest after the step before (False for
        all the first time); out: which are at rest now. Keep it with the
        particles (reorder it with them).
    extra : tuple of ndarray, optional
        ``(a, b)``: pairs listed apart from ``pairs`` (from
        :func:`dormant_pairs`), each a neighbour pair like those listed.
    out : ndarray of bool, optional

    Returns
    -------
    frozen : ndarray of bool
    count : int
        Number of frozen columns.

    Examples
    --------
    >>> import numpy as np
    >>> from landlab_dipm.kernels.cell_list import bin_particles, build_cell_list
    >>> x = np.array([0.0, 1.0, 5.0]); y = np.zeros(3); on = np.ones(3, bool)
    >>> cell_of = bin_particles(x, y, on, origin=(0.0, 0.0), cell_size=2.0,
    ...                         shape=(1, 3))
    >>> start, order = build_cell_list(cell_of, 3)
    >>> pl = build_pair_list(x, y, cells=(cell_of, start, order, 3, 1), radius=2.0)
    >>> rested = np.zeros(3, bool)
    >>> vx = np.array([0.0, 0.5, 0.0])
    >>> resting_columns(vx, 0 * vx, on, pairs=pl, rested=rested)[1]  # once
    0
    >>> frozen, n = resting_columns(vx, 0 * vx, on, pairs=pl, rested=rested)
    >>> frozen.tolist(), n
    ([False, False, True], 1)
    """
    n = vx.shape[0]
    if out is None:
        out = np.zeros(n, dtype=np.bool_)
    still = np.empty(n, dtype=np.bool_)
    _still(vx, vy, active, rested, still)
    _rest_forward(still, pairs.start, pairs.nbr, pairs.bounds, out)
    if extra is None:
        extra = (np.zeros(0, dtype=np.int64),) * 2
    count = _wake_backward(still, active, pairs.start, pairs.nbr, *extra, out)
    return out, int(count)


#: ``block`` (the block of every particle at the build, -1 for none),
#: ``pair_a, pair_b`` (the blocks within two of each other, each pair once,
#: a block with itself included), ``n_blocks`` and ``side`` (m).
DisplacementBlocks = namedtuple(
    "DisplacementBlocks", "block pair_a pair_b n_blocks side"
)


@njit(cache=True)
def _block_layout(x, y, active, xmin, ymin, side, nbx, nby, block, dense):
    # numbers the occupied blocks in the order met, lists the pairs of
    # occupied blocks within two blocks of each other (b >= a's offsets
    # taken from the half stencil, so each pair once)
    dense[:] = -1
    n_occ = 0
    for i in range(x.shape[0]):
        if not active[i]:
            block[i] = -1
            continue
        bx = min(int((x[i] - xmin) / side), nbx - 1)
        by = min(int((y[i] - ymin) / side), nby - 1)
        k = by * nbx + bx
        if dense[k] < 0:
            dense[k] = n_occ
            n_occ += 1
        block[i] = dense[k]
    where = np.empty((n_occ, 2), dtype=np.int64)
    for k in range(nbx * nby):
        if dense[k] >= 0:
            where[dense[k], 0] = k % nbx
            where[dense[k], 1] = k // nbx
    pair_a = np.empty(13 * n_occ, dtype=np.int32)
    pair_b = np.empty(13 * n_occ, dtype=np.int32)
    n_pairs = 0
    for a in range(n_occ):
        bx = where[a, 0]
        by = where[a, 1]
        for oy in range(0, 3):
            for ox in range(-2, 3):
                if oy == 0 and ox < 0:
                    continue  # the other half of the stencil
                cx = bx + ox
                cy = by + oy
                if cx < 0 or cx >= nbx or cy >= nby:
                    continue
                b = dense[cy * nbx + cx]
                if b >= 0:
                    pair_a[n_pairs] = a
                    pair_b[n_pairs] = b
                    n_pairs += 1
    return n_occ, pair_a[:n_pairs], pair_b[:n_pairs]


def displacement_blocks(x, y, active, *, radius, max_blocks):
    """Square blocks of side at least ``radius`` over the active particles.

    The layout of :func:`list_still_valid`, made when the list is built: the
    side is ``radius``, doubled until the blocks over the particles' box are
    no more than ``max_blocks``.

    Examples
    --------
    >>> import numpy as np
    >>> x = np.array([0.0, 1.0, 30.0]); y = np.zeros(3)
    >>> b = displacement_blocks(x, y, np.ones(3, bool), radius=10.0, max_blocks=100)
    >>> b.block.tolist(), b.n_blocks, list(zip(b.pair_a.tolist(), b.pair_b.tolist()))
    ([0, 0, 1], 2, [(0, 0), (1, 1)])
    """
    n = x.shape[0]
    xmin, ymin, xmax, ymax = (float(v) for v in bounding_box(x, y, active))
    if not math.isfinite(xmin):  # no active particle
        xmin = ymin = xmax = ymax = 0.0
    side = float(radius)
    while True:
        nbx = int((xmax - xmin) // side) + 1
        nby = int((ymax - ymin) // side) + 1
        if nbx * nby <= max_blocks:
            break
        side *= 2.0
    block = np.empty(n, dtype=np.int32)
    dense = np.empty(nbx * nby, dtype=np.int32)
    n_occ, pair_a, pair_b = _block_layout(
        x, y, active, xmin, ymin, side, nbx, nby, block, dense
    )
    return DisplacementBlocks(block, pair_a, pair_b, int(n_occ), side)


@njit(cache=True)
def _list_still_valid(x, y, x_ref, y_ref, block, pair_a, pair_b, n_blocks,
                      local2, far2, box):  # fmt: skip
    for b in range(n_blocks):
        box[b, 0] = np.inf
        box[b, 1] = -np.inf
        box[b, 2] = np.inf
        box[b, 3] = -np.inf
    # consecutive particles mostly share a block (they are in cell order):
    # its box is kept in registers and written back when the block changes
    cur = -1
    b0 = b2 = np.inf
    b1 = b3 = -np.inf
    for i in range(x.shape[0]):
        b = block[i]
        if b < 0:
            continue
        if b != cur:
            if cur >= 0:
                box[cur, 0] = b0
                box[cur, 1] = b1
                box[cur, 2] = b2
                box[cur, 3] = b3
            cur = b
            b0 = box[b, 0]
            b1 = box[b, 1]
            b2 = box[b, 2]
            b3 = box[b, 3]
        dx = x[i] - x_ref[i]
        dy = y[i] - y_ref[i]
        b0 = min(b0, dx)
        b1 = max(b1, dx)
        b2 = min(b2, dy)
        b3 = max(b3, dy)
    if cur >= 0:
        box[cur, 0] = b0
        box[cur, 1] = b1
        box[cur, 2] = b2
        box[cur, 3] = b3
    lo_x = np.inf
    hi_x = -np.inf
    lo_y = np.inf
    hi_y = -np.inf
    for b in range(n_blocks):
        lo_x = min(lo_x, box[b, 0])
        hi_x = max(hi_x, box[b, 1])
        lo_y = min(lo_y, box[b, 2])
        hi_y = max(hi_y, box[b, 3])
    if (hi_x - lo_x) ** 2 + (hi_y - lo_y) ** 2 > far2:
        return False
    for k in range(pair_a.shape[0]):
        a = pair_a[k]
        b = pair_b[k]
        wx = max(box[a, 1], box[b, 1]) - min(box[a, 0], box[b, 0])
        wy = max(box[a, 3], box[b, 3]) - min(box[a, 2], box[b, 2])
        if wx * wx + wy * wy > local2:
            return False
    return True


def list_still_valid(x, y, x_ref, y_ref, *, blocks, skin, d_lim, work=None):
    """Whether a list of radius ``d_lim + skin`` built at ``(x_ref, y_ref)``
    still holds every pair closer than ``d_lim``.

    A pair missing from the list was at least ``d_lim + skin`` apart at the
    build, so it is closer than ``d_lim`` now only if the difference of its
    two displacements exceeds ``skin``. For two particles in blocks (of side
    ``s >= d_lim + skin``, :func:`displacement_blocks`) within two of each
    other, that difference is at most the diagonal of the box holding both
    blocks' displacements; for any other pair, which was at least ``2 s``
    apart, it would have to exceed ``2 s - d_lim`` and is at most the
    diagonal of the box of all displacements. The list is valid while the
    first diagonals are at most ``skin`` and the last at most ``2 s -
    d_lim``. Unlike one test on the box of all displacements
    (:func:`relative_displacement`), failures sliding apart, each as a
    whole, do not make the list stale.

    Examples
    --------
    A list of radius 10 m (``d_lim`` 8, skin 2): a column 40 m off slides
    9 m on its own, and the list holds; two neighbours close in by 3 m, more
    than the skin, and it does not:

    >>> import numpy as np
    >>> x = np.array([0.0, 12.0, 40.0]); y = np.zeros(3); on = np.ones(3, bool)
    >>> b = displacement_blocks(x, y, on, radius=10.0, max_blocks=100)
    >>> list_still_valid(x + [0.0, 0.0, 9.0], y, x, y, blocks=b, skin=2.0, d_lim=8.0)
    True
    >>> list_still_valid(x + [1.5, -1.5, 0.0], y, x, y, blocks=b, skin=2.0, d_lim=8.0)
    False
    """
    if work is None or work.shape[0] < blocks.n_blocks:
        work = np.empty((max(blocks.n_blocks, 1), 4))
    far = 2.0 * blocks.side - d_lim
    return bool(
        _list_still_valid(
            x, y, x_ref, y_ref, blocks.block, blocks.pair_a, blocks.pair_b,
            blocks.n_blocks, float(skin) ** 2, far * far if far > 0 else 0.0, work,
        )
    )  # fmt: skip
