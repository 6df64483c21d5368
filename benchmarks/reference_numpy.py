"""A plain numpy + scipy reference of one DIPM time step.

Written from the equations of ``docs/theory.md``, not from the numba kernels,
so that ``tests/test_reference_step.py`` is an independent check of them and
``benchmarks/bench_peers.py`` can time what a straightforward vectorised
implementation of the same step costs.

One step of length ``dt`` for the active columns:

1. neighbours: every pair closer than ``d_lim`` (``scipy.spatial.cKDTree``,
   ``query_pairs``);
2. column height, a Wendland C2 kernel estimate of volume per area,
   ``h_i = (1/kappa) sum_j V_j W(d_ij; R = d_lim)`` (the column itself
   included), ``kappa`` the lattice sum ``A0 sum_lattice W`` that makes an
   undisturbed hexagonal lattice read ``h0``;
3. interaction (eq. 3 with the pair means): the force on *i* from *j* is
   ``rho g (V_i + V_j)/2 * (alpha/3) K0 ((h0_i + h0_j)/2 / d0) (d_lim - d)/d0``
   along ``e_ji``; divided by the mass ``rho V_i`` it is an acceleration;
4. bed-parallel gravity ``-g grad z / sqrt(1 + |grad z|^2)``, with ``grad z``
   the bilinear interpolation of the node gradient (central differences,
   one-sided at the grid edges);
5. the leapfrog with variable steps: the kick lasts ``k = (dt_prev + dt) / 2``
   (``dt / 2`` for the first step); trial velocity ``v* = v + k (a_g +
   a_int)``, then the implicit bed friction of eq. 4 on the speed: ``s = |v*|
   - k g cos(theta) tan(i_cr) |v*|^m``; ``u = 0`` if ``s <= 0``, else ``u``
   solves ``u + k g n^2 h^(-4/3) u^2 = s`` (``h`` floored at ``h_min``),
   taken along ``v*``; then ``x += dt v``;
6. a column outside the node extent, or on ground with a NaN gradient, leaves
   the flow (it keeps its last state and is no longer active).

    python benchmarks/reference_numpy.py      # a small self-timing demo
"""

import math

import numpy as np
from scipy.spatial import cKDTree

__all__ = [
    "GRAVITY",
    "wendland",
    "lattice_kappa",
    "node_gradient",
    "bilinear",
    "pairs_within",
    "heights_and_accelerations",
    "reference_step",
    "ReferenceModel",
]

GRAVITY = 9.80665


def wendland(r, support):
    """Wendland C2 kernel in 2D with unit integral: ``7/(pi R^2)(1-q)^4(1+4q)``."""
    q = np.asarray(r, dtype=float) / support
    w = np.clip(1.0 - q, 0.0, None) ** 4 * (1.0 + 4.0 * q)
    return 7.0 / (math.pi * support * support) * w


def lattice_kappa(d0, support):
    """``A0 sum_j W(|p_j|)`` over the points of a hexagonal lattice of spacing d0."""
    n = int(math.ceil(support / d0)) + 2
    rows = np.arange(-n, n + 1)
    px = d0 * (np.arange(-n, n + 1)[None, :] + 0.5 * (rows[:, None] % 2))
    py = d0 * math.sqrt(3.0) / 2.0 * rows[:, None] * np.ones((1, 2 * n + 1))
    r = np.hypot(px, py).ravel()
    area = math.sqrt(3.0) / 2.0 * d0 * d0
    return float(area * wendland(r[r < support], support).sum())


def node_gradient(z, shape, dx):
    """``(dz/dx, dz/dy)`` at every node: central differences, one-sided at edges.

    ``z`` is in node order (row 0 at the bottom, as Landlab).
    """
    zz = np.asarray(z, dtype=float).reshape(shape)
    gx = np.empty_like(zz)
    gy = np.empty_like(zz)
    gx[:, 1:-1] = (zz[:, 2:] - zz[:, :-2]) / (2.0 * dx)
    gx[:, 0] = (zz[:, 1] - zz[:, 0]) / dx
    gx[:, -1] = (zz[:, -1] - zz[:, -2]) / dx
    gy[1:-1, :] = (zz[2:, :] - zz[:-2, :]) / (2.0 * dx)
    gy[0, :] = (zz[1, :] - zz[0, :]) / dx
    gy[-1, :] = (zz[-1, :] - zz[-2, :]) / dx
    return gx.ravel(), gy.ravel()


def bilinear(values, x, y, geom):
    """Bilinear interpolation of a node field at points; NaN outside the nodes."""
    x0, y0, dx, nrows, ncols = geom
    fx = (np.asarray(x) - x0) / dx
    fy = (np.asarray(y) - y0) / dx
    inside = (fx >= 0) & (fy >= 0) & (fx <= ncols - 1) & (fy <= nrows - 1)
    c = np.clip(np.floor(np.where(inside, fx, 0.0)).astype(np.int64), 0, ncols - 2)
    r = np.clip(np.floor(np.where(inside, fy, 0.0)).astype(np.int64), 0, nrows - 2)
    tx = fx - c
    ty = fy - r
    v = values.reshape(nrows, ncols)
    out = (
        v[r, c] * (1 - tx) * (1 - ty)
        + v[r, c + 1] * tx * (1 - ty)
        + v[r + 1, c] * (1 - tx) * ty
        + v[r + 1, c + 1] * tx * ty
    )
    return np.where(inside, out, np.nan)


def pairs_within(x, y, d_lim):
    """Index pairs ``(i, j)``, ``i < j``, closer than ``d_lim``, and their distance."""
    pts = np.column_stack([x, y])
    tree = cKDTree(pts)
    pairs = tree.query_pairs(d_lim, output_type="ndarray")
    i, j = pairs[:, 0], pairs[:, 1]
    d = np.hypot(x[i] - x[j], y[i] - y[j])
    keep = d < d_lim
    return i[keep], j[keep], d[keep]


def heights_and_accelerations(x, y, volume, h0, *, d0, d_lim, k0, alpha, gravity):
    """Column height and interaction acceleration of a set of (active) columns."""
    n = x.shape[0]
    i, j, d = pairs_within(x, y, d_lim)
    kappa = lattice_kappa(d0, d_lim)
    w = wendland(d, d_lim)
    # every column sees itself at distance 0, and each pair both ways
    h = volume * wendland(0.0, d_lim)
    h += np.bincount(i, weights=volume[j] * w, minlength=n)
    h += np.bincount(j, weights=volume[i] * w, minlength=n)
    h /= kappa
    # eq. 3, pair mean h0, harmonic mean weight: force per unit (rho g) on i
    f = (
        (alpha / 3.0)
        * k0
        * (0.5 * (h0[i] + h0[j]) / d0)
        * ((d_lim - d) / d0)
        * 2.0
        * volume[i]
        * volume[j]
        / (volume[i] + volume[j])
    )
    ok = d > 0
    ex = np.where(ok, (x[i] - x[j]) / np.where(ok, d, 1.0), 0.0)
    ey = np.where(ok, (y[i] - y[j]) / np.where(ok, d, 1.0), 0.0)
    fx = gravity * f * ex
    fy = gravity * f * ey
    ax = (
        np.bincount(i, weights=fx, minlength=n)
        - np.bincount(j, weights=fx, minlength=n)
    ) / volume
    ay = (
        np.bincount(i, weights=fy, minlength=n)
        - np.bincount(j, weights=fy, minlength=n)
    ) / volume
    return h, ax, ay


def reference_step(
    state,
    dt,
    *,
    kick=None,
    grad,
    geom,
    d0,
    d_lim_ratio=2.0,
    k0=0.5,
    alpha=0.6,
    m=0.0,
    gravity=GRAVITY,
    h_min=1e-3,
):
    """Advance ``state`` (a dict of per-column arrays) by one step of ``dt``, in place.

    ``kick`` is the time the forces act (default ``dt``).
    ``state`` holds ``x, y, vx, vy, volume, h0, manning_n, tan_icr, active``;
    ``h`` (column height used in the step) is written to it as well. ``grad``
    is the node gradient ``(gx, gy)``, ``geom`` is ``(x0, y0, dx, nrows,
    ncols)``. Returns ``state``.
    """
    s = state
    k = dt if kick is None else kick
    act = np.flatnonzero(s["active"])
    x, y = s["x"][act], s["y"][act]
    vx, vy = s["vx"][act], s["vy"][act]
    h, ax, ay = heights_and_accelerations(
        x,
        y,
        s["volume"][act],
        s["h0"][act],
        d0=d0,
        d_lim=d_lim_ratio * d0,
        k0=k0,
        alpha=alpha,
        gravity=gravity,
    )
    s["h"][act] = h
    gx = bilinear(grad[0], x, y, geom)
    gy = bilinear(grad[1], x, y, geom)
    on_bed = np.isfinite(gx) & np.isfinite(gy)
    gx = np.where(on_bed, gx, 0.0)
    gy = np.where(on_bed, gy, 0.0)
    # Along-bed formulation (docs/theory.md, "Formulation"): (vx, vy) is the
    # along-bed velocity; its horizontal part has the same heading e and the
    # magnitude S / sqrt(1 + (e . G)^2).
    g2 = 1.0 + gx * gx + gy * gy
    cos_t = 1.0 / np.sqrt(g2)
    s_old = np.hypot(vx, vy)
    slope_along = np.where(
        s_old > 0, (vx * gx + vy * gy) / np.where(s_old > 0, s_old, 1.0), 0.0
    )
    horiz = 1.0 / np.sqrt(1.0 + slope_along**2)
    # the horizontal force per unit mass (pair push minus g grad z) through
    # the inverse bed metric (I + G G^T)^-1
    fx = ax - gravity * gx
    fy = ay - gravity * gy
    gf = (gx * fx + gy * fy) / g2
    ux = vx * horiz + k * (fx - gx * gf)
    uy = vy * horiz + k * (fy - gy * gf)
    uh = np.hypot(ux, uy)
    speed = np.sqrt(uh**2 + (ux * gx + uy * gy) ** 2)  # along the bed
    yield_decel = gravity * cos_t * s["tan_icr"][act]
    if m != 0.0:
        yield_decel = yield_decel * speed**m
    rest = speed - k * yield_decel
    c = k * gravity * s["manning_n"][act] ** 2 / np.maximum(h, h_min) ** (4.0 / 3.0)
    # u + c u^2 = rest, the root that is >= 0 (written so c = 0 is fine)
    u = np.where(
        rest > 0, 2.0 * rest / (1.0 + np.sqrt(1.0 + 4.0 * c * np.maximum(rest, 0))), 0.0
    )
    scale = np.where(speed > 0, u / np.where(speed > 0, speed, 1.0), 0.0)
    ux *= scale  # the horizontal velocity of the move
    uy *= scale
    # the stored velocity: heading of the move, magnitude the along-bed speed
    to_bed = np.where(uh > 0, speed / np.where(uh > 0, uh, 1.0), 0.0)
    vx_new = ux * to_bed
    vy_new = uy * to_bed
    nx = x + dt * ux
    ny = y + dt * uy
    x0, y0, dx, nrows, ncols = geom
    inside = (
        (nx >= x0)
        & (ny >= y0)
        & (nx <= x0 + (ncols - 1) * dx)
        & (ny <= y0 + (nrows - 1) * dx)
    )
    moved = act[on_bed]
    s["vx"][moved] = vx_new[on_bed]
    s["vy"][moved] = vy_new[on_bed]
    s["x"][moved] = nx[on_bed]
    s["y"][moved] = ny[on_bed]
    s["active"][act[~on_bed | ~inside]] = False
    return s


class ReferenceModel:
    """The reference step on a grid: state, bed gradient and parameters together.

    Parameters
    ----------
    z : ndarray
        Elevation at node (node order).
    geom : tuple
        ``(x0, y0, dx, nrows, ncols)``.
    x, y, volume, h0 : ndarray
        Columns.
    manning_n, critical_angle_deg, d0 : float
        As the component's ``manning_n``, ``critical_angle_deg``, ``spacing``.
    """

    def __init__(self, z, geom, x, y, volume, h0, *, manning_n=0.1,
                 critical_angle_deg=6.0, d0=5.0, **params):  # fmt: skip
        n = x.shape[0]
        self.geom = geom
        self.grad = node_gradient(z, (geom[3], geom[4]), geom[2])
        self.d0 = d0
        self.params = params
        self.dt_prev = 0.0
        self.state = {
            "x": np.array(x, dtype=float),
            "y": np.array(y, dtype=float),
            "vx": np.zeros(n),
            "vy": np.zeros(n),
            "volume": np.array(volume, dtype=float),
            "h0": np.array(h0, dtype=float),
            "h": np.array(h0, dtype=float),
            "manning_n": np.full(n, float(manning_n)),
            "tan_icr": np.full(n, math.tan(math.radians(critical_angle_deg))),
            "active": np.ones(n, dtype=bool),
        }

    def step(self, dt):
        """One step of ``dt`` seconds (kick ``(dt_prev + dt) / 2``)."""
        reference_step(
            self.state,
            dt,
            kick=0.5 * (self.dt_prev + dt),
            grad=self.grad,
            geom=self.geom,
            d0=self.d0,
            **self.params,
        )
        self.dt_prev = dt


def _demo():
    import time

    from landlab_dipm.seeding import column_area, hex_lattice

    d0, h0 = 5.0, 2.0
    x, y = hex_lattice(200.0, 200.0, 700.0, 700.0, d0)
    geom = (0.0, 0.0, 10.0, 100, 100)
    xx = np.tile(np.arange(100) * 10.0, 100)
    z = 1e3 - xx * math.tan(math.radians(25.0))
    model = ReferenceModel(
        z, geom, x, y, np.full(x.size, h0 * column_area(d0)), np.full(x.size, h0), d0=d0
    )
    model.step(0.05)
    t0 = time.perf_counter()
    for _ in range(5):
        model.step(0.05)
    dt = (time.perf_counter() - t0) / 5
    print(
        f"{x.size} columns: {dt * 1e3:.1f} ms per step, "
        f"{x.size / dt:.3e} particle-steps/s"
    )


if __name__ == "__main__":
    _demo()
