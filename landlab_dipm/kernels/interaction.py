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

The loop gathers (each particle writes only its own entries), so it runs in
parallel with results independent of the number of threads.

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


@njit(cache=True, parallel=True, fastmath=FASTMATH)
def _pair_interaction(
    x,
    y,
    volume,
    h0,
    cell_of,
    cell_start,
    order,
    ncx,
    ncy,
    kx,
    ky,
    d_lim,
    force_coef,
    height_coef,
    ax,
    ay,
    h,
):
    n = x.shape[0]
    d_lim2 = d_lim * d_lim
    inv_r = 1.0 / d_lim
    for i in prange(n):
        c = cell_of[i]
        if c < 0:
            ax[i] = 0.0
            ay[i] = 0.0
            h[i] = 0.0
            continue
        cy = c // ncx
        cx = c - cy * ncx
        c_lo = max(cx - kx, 0)
        c_hi = min(cx + kx, ncx - 1)
        xi = x[i]
        yi = y[i]
        vi = volume[i]
        h0i = h0[i]
        sx = 0.0
        sy = 0.0
        sh = 0.0
        for row in range(max(cy - ky, 0), min(cy + ky, ncy - 1) + 1):
            start = cell_start[row * ncx + c_lo]
            stop = cell_start[row * ncx + c_hi + 1]
            for k in range(start, stop):
                j = order[k]
                dx = xi - x[j]
                dy = yi - y[j]
                r2 = dx * dx + dy * dy
                if r2 < d_lim2:
                    r = math.sqrt(r2)
                    sh += volume[j] * _wendland(r * inv_r)
                    if r > 0.0:
                        # f_ij * weight: (h0_i + h0_j)/2 * 2 V_i V_j/(V_i + V_j)
                        vj = volume[j]
                        s = (h0i + h0[j]) * vi * vj / (vi + vj) * (d_lim - r) / r
                        sx += s * dx
                        sy += s * dy
        ax[i] = force_coef * sx / vi
        ay[i] = force_coef * sy / vi
        h[i] = height_coef * sh


@njit(cache=True, parallel=True, fastmath=FASTMATH)
def _pair_interaction_sorted(
    x,
    y,
    volume,
    h0,
    cell_of,
    cell_start,
    ncx,
    ncy,
    kx,
    ky,
    d_lim,
    force_coef,
    height_coef,
    ax,
    ay,
    h,
):
    # Same as _pair_interaction for particles stored in cell order: the
    # neighbours of a cell row range are contiguous, no indirection, so the
    # masked inner loop vectorises.
    n = x.shape[0]
    d_lim2 = d_lim * d_lim
    inv_r = 1.0 / d_lim
    for i in prange(n):
        c = cell_of[i]
        if c < 0:
            ax[i] = 0.0
            ay[i] = 0.0
            h[i] = 0.0
            continue
        cy = c // ncx
        cx = c - cy * ncx
        c_lo = max(cx - kx, 0)
        c_hi = min(cx + kx, ncx - 1)
        xi = x[i]
        yi = y[i]
        vi = volume[i]
        h0i = h0[i]
        sx = 0.0
        sy = 0.0
        sh = 0.0
        for row in range(max(cy - ky, 0), min(cy + ky, ncy - 1) + 1):
            start = cell_start[row * ncx + c_lo]
            stop = cell_start[row * ncx + c_hi + 1]
            for j in range(start, stop):
                dx = xi - x[j]
                dy = yi - y[j]
                r2 = dx * dx + dy * dy
                if r2 < d_lim2:
                    r = math.sqrt(r2)
                    sh += volume[j] * _wendland(r * inv_r)
                    if r > 0.0:
                        vj = volume[j]
                        s = (h0i + h0[j]) * vi * vj / (vi + vj) * (d_lim - r) / r
                        sx += s * dx
                        sy += s * dy
        ax[i] = force_coef * sx / vi
        ay[i] = force_coef * sy / vi
        h[i] = height_coef * sh


def pair_interaction(
    x,
    y,
    volume,
    h0,
    *,
    cells,
    d0,
    d_lim,
    k0,
    alpha,
    gravity,
    kappa,
    out=None,
):
    """Interaction acceleration (eq. 3) and column height of every particle.

    Parameters
    ----------
    x, y : ndarray of float
        Positions (m).
    volume : ndarray of float
        Column volume ``V`` (m3).
    h0 : ndarray of float
        Initial column height ``h0`` (m) used by eq. 3.
    cells : tuple
        ``(cell_of, cell_start, order, ncx, ncy[, kx, ky])`` from
        :func:`~landlab_dipm.kernels.cell_list.build_cell_list`. A particle's
        neighbours are searched ``kx`` cells to either side and ``ky`` rows up
        and down (default 1 and 1), so cells must be at least ``d_lim / kx``
        wide and ``d_lim / ky`` high. Particles in cell -1 are skipped. ``order=None``
        states that the particles are already stored in cell order
        (``cell_start`` then indexes them directly), the fast path.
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
    cell_of, cell_start, order, ncx, ncy = cells[:5]
    kx, ky = cells[5:] if len(cells) == 7 else (1, 1)
    force_coef = gravity * alpha / 3.0 * k0 / d0**2
    height_coef = 7.0 / (math.pi * d_lim**2) / kappa
    if order is None:
        _pair_interaction_sorted(
            x, y, volume, h0, cell_of, cell_start, ncx, ncy, kx, ky, d_lim,
            force_coef, height_coef, ax, ay, h,
        )  # fmt: skip
    else:
        _pair_interaction(
            x, y, volume, h0, cell_of, cell_start, order, ncx, ncy, kx, ky,
            d_lim, force_coef, height_coef, ax, ay, h,
        )  # fmt: skip
    return ax, ay, h
