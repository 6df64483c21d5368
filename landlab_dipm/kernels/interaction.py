"""Column-to-column interaction (paper eq. 3) and column height.

One pass over the neighbours of every particle computes both

* the interaction acceleration, the linear pair repulsion of eq. 3,

  .. math:: f_{ij} = \\frac{\\alpha}{3} K_0 \\frac{h_0}{d_0}
            \\frac{d_{lim} - d_{ij}}{d_0}, \\qquad d_{ij} < d_{lim},

  a force per unit column weight, so the acceleration of particle *i* is
  ``g f_ij`` along the line from *j* to *i*. Columns of unequal size use the
  pair mean ``h0 = (h0_i + h0_j) / 2`` and the harmonic mean weight
  ``2 V_i V_j / (V_i + V_j)``, which keeps the pair forces equal and opposite
  (momentum is conserved), reduces to eq. 3 for equal columns, and never
  pushes a column harder than twice eq. 3 whatever its neighbour (with the
  arithmetic mean a thin rim column next to thick ones was pushed by
  ``(V_i + V_j)/(2 V_i)`` times eq. 3, without bound: the rim of a pile at
  rest blew out at 2.9 m/s);

* the column height, a kernel estimate of volume per unit area

  .. math:: h_i = \\frac{1}{\\kappa} \\sum_j V_j W(d_{ij}; R = d_{lim}),

  with the Wendland C2 kernel ``W`` and ``kappa`` the lattice sum that makes
  an undisturbed hexagonal lattice of spacing ``d0`` and volume
  ``V = h0 * sqrt(3)/2 * d0**2`` read exactly ``h0`` (see
  :func:`hex_kernel_sum`).

Each pair within ``d_lim`` is evaluated once, from a half neighbour list
(:mod:`.neighbours`), and its force and kernel weight are given to both
columns; the list is cut into fixed chunks with a halo buffer each, added in
chunk order, so the loop runs in parallel with results independent of the
number of threads (to the last bit).

Cells need not be square: with cells ``d_lim/kx`` wide and ``d_lim/ky`` high
the search covers ``(2 kx + 1)/kx x (2 ky + 1)/ky`` times ``d_lim**2``
instead of ``9 d_lim**2`` (``kx = 4, ky = 2``: 5.6, 38 % fewer candidates;
cells in a row stay contiguous, so each of the ``2 ky + 1`` rows is still one
contiguous range).
"""

import math

import numpy as np
from numba import njit, prange

from ._config import FASTMATH
from .neighbours import build_pair_list

__all__ = ["wendland_c2", "hex_kernel_sum", "pair_interaction"]


@njit(cache=True, fastmath=FASTMATH, inline="always")
def _wendland(q):
    if q >= 1.0:
        return 0.0
    t = 1.0 - q
    t2 = t * t
    return t2 * t2 * (1.0 + 4.0 * q)


def wendland_c2(r, support):
    """Wendland C2 kernel in 2D, normalised to unit integral.

    ``W(r) = 7 / (pi R^2) (1 - q)^4 (1 + 4 q)`` for ``q = r / R < 1``.

    Examples
    --------
    >>> import numpy as np
    >>> r = np.linspace(0.0, 1.0, 20001)
    >>> area = np.trapezoid(wendland_c2(r, 1.0) * 2 * np.pi * r, r)
    >>> round(float(area), 6)
    1.0
    """
    q = np.asarray(r, dtype=float) / support
    w = np.where(q < 1.0, (1.0 - q) ** 4 * (1.0 + 4.0 * q), 0.0)
    return 7.0 / (math.pi * support**2) * w


def hex_lattice_offsets(spacing, radius):
    """Offsets of the hexagonal lattice points within ``radius`` of a point.

    The origin itself is included.

    Examples
    --------
    >>> off = hex_lattice_offsets(1.0, 1.01)
    >>> len(off)  # the point and its six nearest neighbours
    7
    """
    n = int(math.ceil(radius / spacing)) + 2
    i, j = np.meshgrid(np.arange(-n, n + 1), np.arange(-n, n + 1), indexing="ij")
    x = spacing * (i + 0.5 * (j % 2))
    y = spacing * (math.sqrt(3.0) / 2.0) * j
    r = np.hypot(x, y)
    keep = r < radius
    return np.column_stack([x[keep], y[keep]])


def hex_kernel_sum(d0, support):
    """Lattice sum ``kappa = A0 * sum_j W(d_j)`` of a hexagonal lattice.

    ``A0 = sqrt(3)/2 d0**2`` is the area per particle, so ``kappa`` tends to 1
    as ``support / d0`` grows; for ``d_lim / d0 = 2`` it corrects the few per
    cent by which a coarse lattice sum misses the kernel integral.

    Examples
    --------
    >>> round(hex_kernel_sum(1.0, 20.0), 4)
    1.0
    """
    off = hex_lattice_offsets(d0, support)
    a0 = math.sqrt(3.0) / 2.0 * d0**2
    return float(a0 * wendland_c2(np.hypot(off[:, 0], off[:, 1]), support).sum())


@njit(cache=True, fastmath=FASTMATH, inline="always")
def _pair_force(dx, dy, r, vi, vj, h0i, h0j, d_lim):
    # eq. 3 times the pair weight: (h0_i + h0_j)/2 * 2 V_i V_j/(V_i + V_j),
    # along (dx, dy) from j to i; zero for coincident columns
    if r > 0.0:
        s = (h0i + h0j) * vi * vj / (vi + vj) * (d_lim - r) / r
        return s * dx, s * dy
    return 0.0, 0.0


@njit(cache=True, parallel=True, fastmath=FASTMATH)
def _pair_forces(
    x, y, volume, h0, active, frozen, start, nbr, bounds, halo_end, halo_off,
    d_lim, ax, ay, h, halo_x, halo_y, halo_h,
):  # fmt: skip
    # Raw sums, each pair once: chunk b owns particles bounds[b]:bounds[b+1]
    # and writes their sums directly; what it gives to particles beyond its
    # end goes to its halo (halo_*[halo_off[b] + j - bounds[b+1]]).
    # Frozen particles keep their values: pairs of two are skipped, and the
    # share of a frozen particle in a pair with a moving one is not added.
    d_lim2 = d_lim * d_lim
    inv_r = 1.0 / d_lim
    for b in prange(bounds.shape[0] - 1):
        lo = bounds[b]
        hi = bounds[b + 1]
        off = halo_off[b] - hi
        for i in range(lo, hi):
            if not frozen[i]:
                ax[i] = 0.0
                ay[i] = 0.0
                h[i] = 0.0
        for k in range(halo_off[b], halo_off[b + 1]):
            halo_x[k] = 0.0
            halo_y[k] = 0.0
            halo_h[k] = 0.0
        for i in range(lo, hi):
            if not active[i]:
                continue
            fi = frozen[i]
            xi = x[i]
            yi = y[i]
            vi = volume[i]
            h0i = h0[i]
            sx = 0.0
            sy = 0.0
            sh = vi  # the column itself, W(0) = 1
            for k in range(start[i], start[i + 1]):
                j = nbr[k]
                fj = frozen[j]
                if fi and fj:
                    continue
                dx = xi - x[j]
                dy = yi - y[j]
                r2 = dx * dx + dy * dy
                if r2 < d_lim2:
                    r = math.sqrt(r2)
                    w = _wendland(r * inv_r)
                    vj = volume[j]
                    sh += vj * w
                    fx, fy = _pair_force(dx, dy, r, vi, vj, h0i, h0[j], d_lim)
                    sx += fx
                    sy += fy
                    if not fj:
                        if j < hi:
                            ax[j] -= fx
                            ay[j] -= fy
                            h[j] += vi * w
                        else:
                            halo_x[off + j] -= fx
                            halo_y[off + j] -= fy
                            halo_h[off + j] += vi * w
            if not fi:
                ax[i] += sx
                ay[i] += sy
                h[i] += sh


@njit(cache=True, fastmath=FASTMATH)
def _extra_pair_forces(x, y, volume, h0, frozen, pair_a, pair_b, d_lim, ax, ay, h):
    # Raw sums of pairs listed apart from the half list (serial, in list
    # order, so the sums do not depend on the thread count).
    d_lim2 = d_lim * d_lim
    inv_r = 1.0 / d_lim
    for k in range(pair_a.shape[0]):
        i = pair_a[k]
        j = pair_b[k]
        fi = frozen[i]
        fj = frozen[j]
        if fi and fj:
            continue
        dx = x[i] - x[j]
        dy = y[i] - y[j]
        r2 = dx * dx + dy * dy
        if r2 < d_lim2:
            r = math.sqrt(r2)
            w = _wendland(r * inv_r)
            vi = volume[i]
            vj = volume[j]
            fx, fy = _pair_force(dx, dy, r, vi, vj, h0[i], h0[j], d_lim)
            if not fi:
                ax[i] += fx
                ay[i] += fy
                h[i] += vj * w
            if not fj:
                ax[j] -= fx
                ay[j] -= fy
                h[j] += vi * w


@njit(cache=True, parallel=True, fastmath=FASTMATH)
def _reduce_halos(
    volume, active, frozen, bounds, halo_end, halo_off, force_coef, height_coef,
    ax, ay, h, halo_x, halo_y, halo_h,
):  # fmt: skip
    # Adds the halos into each chunk in chunk order (so the sums do not
    # depend on the thread count), then scales the sums.
    nchunks = bounds.shape[0] - 1
    for c in prange(nchunks):
        lo = bounds[c]
        hi = bounds[c + 1]
        for b in range(c):
            if halo_end[b] <= lo:
                continue
            off = halo_off[b] - bounds[b + 1]
            for i in range(lo, min(hi, halo_end[b])):
                if frozen[i]:
                    continue
                ax[i] += halo_x[off + i]
                ay[i] += halo_y[off + i]
                h[i] += halo_h[off + i]
        for i in range(lo, hi):
            if frozen[i]:
                continue
            if active[i]:
                vi = volume[i]
                ax[i] = force_coef * ax[i] / vi
                ay[i] = force_coef * ay[i] / vi
                h[i] = height_coef * h[i]
            else:
                ax[i] = 0.0
                ay[i] = 0.0
                h[i] = 0.0


def pair_interaction(
    x,
    y,
    volume,
    h0,
    *,
    cells=None,
    pairs=None,
    active=None,
    frozen=None,
    extra=None,
    d0,
    d_lim,
    k0,
    alpha,
    gravity,
    kappa,
    out=None,
    work=None,
):
    """Interaction acceleration (eq. 3) and column height of every particle.

    Each pair is evaluated once and its force given to both columns
    (Newton's third law); the sums are independent of the thread count
    (see :mod:`~landlab_dipm.kernels.neighbours`).

    Parameters
    ----------
    x, y : ndarray of float
        Positions (m).
    volume : ndarray of float
        Column volume ``V`` (m3).
    h0 : ndarray of float
        Initial column height ``h0`` (m) used by eq. 3.
    cells : tuple, optional
        ``(cell_of, cell_start, order, ncx, ncy[, kx, ky])`` from
        :func:`~landlab_dipm.kernels.cell_list.build_cell_list`: the pairs
        are listed from it (radius ``d_lim``). A particle's neighbours are
        searched ``kx`` cells to either side and ``ky`` rows up and down
        (default 1 and 1), so cells must be at least ``d_lim / kx`` wide and
        ``d_lim / ky`` high. Particles in cell -1 are skipped. ``order=None``
        states that the particles are already stored in cell order
        (``cell_start`` then indexes them directly), the fast path.
    pairs : PairList, optional
        Instead of ``cells``: a half list from
        :func:`~landlab_dipm.kernels.neighbours.build_pair_list` of radius at
        least ``d_lim`` (a Verlet list with a skin), listing active
        particles only.
    active : ndarray of bool, optional
        With ``pairs``: the particles taking part (default all).
    frozen : ndarray of bool, optional
        With ``pairs``: columns at rest whose neighbours are all at rest
        (:func:`~landlab_dipm.kernels.neighbours.resting_columns`); their
        entries of ``out`` are left as they are (the values of the last
        call, which have not changed), and their pairs with one another are
        skipped.
    extra : tuple of ndarray, optional
        With ``pairs``: ``(a, b)``, pairs listed apart from ``pairs``
        (:func:`~landlab_dipm.kernels.neighbours.dormant_pairs`), evaluated
        after them.
    d0 : float
        Initial particle spacing ``d0`` (m).
    d_lim : float
        Interaction range ``d_lim`` (m).
    k0 : float
        Earth pressure coefficient ``K0`` (-).
    alpha : float
        Pair coefficient ``alpha`` (-).
    gravity : float
        ``g`` (m s-2).
    kappa : float
        Lattice sum from :func:`hex_kernel_sum`.
    out : tuple of ndarray, optional
        ``(ax, ay, h)`` arrays to fill.
    work : tuple of ndarray, optional
        Three float arrays of at least ``pairs.halo_off[-1]`` for the chunk
        halos (allocated when missing or short).

    Returns
    -------
    ax, ay : ndarray of float
        Interaction acceleration (m s-2).
    h : ndarray of float
        Column height (m).

    Examples
    --------
    Two equal columns ``d0 = 1`` apart repel with ``g (alpha/3) K0 h0/d0
    (d_lim - d)/d0`` each, equal and opposite:

    >>> import numpy as np
    >>> from landlab_dipm.kernels.cell_list import bin_particles, build_cell_list
    >>> x = np.array([0.5, 1.5]); y = np.array([0.5, 0.5])
    >>> cell_of = bin_particles(x, y, np.ones(2, bool), origin=(0.0, 0.0),
    ...                         cell_size=2.0, shape=(1, 1))
    >>> start, order = build_cell_list(cell_of, 1)
    >>> ax, ay, h = pair_interaction(
    ...     x, y, np.ones(2), np.ones(2), cells=(cell_of, start, order, 1, 1),
    ...     d0=1.0, d_lim=2.0, k0=1.0, alpha=0.6, gravity=10.0, kappa=1.0)
    >>> ax.tolist()
    [-2.0, 2.0]
    """
    n = x.shape[0]
    if out is None:
        out = (np.empty(n), np.empty(n), np.empty(n))
    ax, ay, h = out
    if pairs is None:
        if cells is None:
            raise ValueError("pair_interaction: give cells= or pairs=")
        pairs = build_pair_list(x, y, cells=cells, radius=d_lim)
        active = cells[0] >= 0
    elif active is None:
        active = np.ones(n, dtype=np.bool_)
    if frozen is None:
        frozen = np.zeros(n, dtype=np.bool_)
    nhalo = int(pairs.halo_off[-1])
    if work is None or work[0].shape[0] < nhalo:
        work = (np.empty(nhalo), np.empty(nhalo), np.empty(nhalo))
    force_coef = gravity * alpha / 3.0 * k0 / d0**2
    height_coef = 7.0 / (math.pi * d_lim**2) / kappa
    _pair_forces(
        x, y, volume, h0, active, frozen, pairs.start, pairs.nbr, pairs.bounds,
        pairs.halo_end, pairs.halo_off, d_lim, ax, ay, h, *work,
    )  # fmt: skip
    if extra is not None and extra[0].shape[0]:
        _extra_pair_forces(x, y, volume, h0, frozen, *extra, d_lim, ax, ay, h)
    _reduce_halos(
        volume, active, frozen, pairs.bounds, pairs.halo_end, pairs.halo_off,
        force_coef, height_coef, ax, ay, h, *work,
    )  # fmt: skip
    return ax, ay, h
