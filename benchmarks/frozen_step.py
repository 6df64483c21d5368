"""FROZEN: the kernel step as it was before issue 17, for the benchmark only.

A verbatim copy of the numba path that ``bench_kernel.py`` timed as
``kernel`` at e1be39d (cell list + sorted pair interaction + motion): every
step bins the columns into cells of ``d_lim/4 x d_lim/2``, counting-sorts
them, gathers every particle array into cell order, evaluates each pair
twice (once from each side) and advances the columns. Nothing in the
package imports it and it must not be edited: it exists so that
``bench_kernel.py`` can time today's step and the frozen one in the same
run, on the same machine and state, and report their ratio (the machine's
speed varies by 2x between runs). Its helpers (bilinear read, bed gravity,
friction) are copied as well, so a later change of theirs does not move the
reference.
"""

import math

import numpy as np
from numba import njit, prange

FASTMATH = {"nsz", "arcp", "contract", "afn", "reassoc"}
STATUS_OK, STATUS_LEFT, STATUS_NONFINITE, STATUS_NODATA, STATUS_BLOCKED = range(5)
NODATA_WALL = 1


@njit(cache=True, parallel=True)
def _bin_particles(x, y, active, x0, y0, size_x, size_y, ncx, ncy, cell_of):
    n = x.shape[0]
    inv_x = 1.0 / size_x
    inv_y = 1.0 / size_y
    for i in prange(n):
        if not active[i]:
            cell_of[i] = -1
            continue
        cx = int(np.floor((x[i] - x0) * inv_x))
        cy = int(np.floor((y[i] - y0) * inv_y))
        if cx < 0:
            cx = 0
        elif cx >= ncx:
            cx = ncx - 1
        if cy < 0:
            cy = 0
        elif cy >= ncy:
            cy = ncy - 1
        cell_of[i] = cy * ncx + cx


@njit(cache=True)
def _counting_sort(cell_of, ncells, cell_start, order):
    for c in range(ncells + 1):
        cell_start[c] = 0
    n = cell_of.shape[0]
    for i in range(n):
        c = cell_of[i]
        if c >= 0:
            cell_start[c + 1] += 1
    for c in range(ncells):
        cell_start[c + 1] += cell_start[c]
    n_in = cell_start[ncells]
    tail = n_in
    for i in range(n):
        c = cell_of[i]
        if c >= 0:
            order[cell_start[c]] = i
            cell_start[c] += 1
        else:
            order[tail] = i
            tail += 1
    for c in range(ncells, 0, -1):
        cell_start[c] = cell_start[c - 1]
    cell_start[0] = 0
    return n_in


@njit(cache=True, parallel=True)
def _gather(src, order, out):
    for k in prange(order.shape[0]):
        out[k] = src[order[k]]


@njit(cache=True)
def _bounding_box(x, y, active):
    xmin = np.inf
    ymin = np.inf
    xmax = -np.inf
    ymax = -np.inf
    for i in range(x.shape[0]):
        if active[i]:
            xmin = min(xmin, x[i])
            xmax = max(xmax, x[i])
            ymin = min(ymin, y[i])
            ymax = max(ymax, y[i])
    return xmin, ymin, xmax, ymax


@njit(cache=True, fastmath=FASTMATH, inline="always")
def _wendland(q):
    if q >= 1.0:
        return 0.0
    t = 1.0 - q
    t2 = t * t
    return t2 * t2 * (1.0 + 4.0 * q)


@njit(cache=True, parallel=True, fastmath=FASTMATH)
def _pair_interaction_sorted(
    x, y, volume, h0, cell_of, cell_start, ncx, ncy, kx, ky, d_lim,
    force_coef, height_coef, ax, ay, h,
):  # fmt: skip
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


@njit(cache=True, fastmath=FASTMATH, inline="always")
def _bilinear_at(values, x0, y0, dx, nrows, ncols, x, y):
    fx = (x - x0) / dx
    fy = (y - y0) / dx
    if not (fx >= 0.0 and fy >= 0.0 and fx <= ncols - 1 and fy <= nrows - 1):
        return np.nan
    c = min(int(fx), ncols - 2)
    r = min(int(fy), nrows - 2)
    tx = fx - c
    ty = fy - r
    k = r * ncols + c
    return (
        values[k] * (1.0 - tx) * (1.0 - ty)
        + values[k + 1] * tx * (1.0 - ty)
        + values[k + ncols] * (1.0 - tx) * ty
        + values[k + ncols + 1] * tx * ty
    )


@njit(cache=True, fastmath=FASTMATH, inline="always")
def _nearest_node_at(x0, y0, dx, nrows, ncols, x, y):
    c = int(np.floor((x - x0) / dx + 0.5))
    r = int(np.floor((y - y0) / dx + 0.5))
    if c < 0 or r < 0 or c >= ncols or r >= nrows:
        return -1
    return r * ncols + c


@njit(cache=True, fastmath=FASTMATH, inline="always")
def _bed_gravity(gx, gy, gravity):
    inv = 1.0 / (1.0 + gx * gx + gy * gy)
    return -gravity * gx * inv, -gravity * gy * inv, math.sqrt(inv)


@njit(cache=True, fastmath=FASTMATH, inline="always")
def _friction_speed(speed, h, n, tan_icr, cos_theta, dt, m, gravity):
    yield_decel = gravity * cos_theta * tan_icr
    if m != 0.0:
        yield_decel *= speed**m
    s = speed - dt * yield_decel
    if s <= 0.0:
        return 0.0
    c = dt * gravity * n * n / h ** (4.0 / 3.0)
    return 2.0 * s / (1.0 + math.sqrt(1.0 + 4.0 * c * s))


@njit(cache=True, parallel=True, fastmath=FASTMATH)
def _advance(
    x, y, vx, vy, ax, ay, h, n, tan_icr, active, grad_x, grad_y, x0, y0, dx,
    nrows, ncols, dt, m, gravity, h_min, nodata, node, status,
):  # fmt: skip
    x_max = x0 + (ncols - 1) * dx
    y_max = y0 + (nrows - 1) * dx
    for i in prange(x.shape[0]):
        status[i] = STATUS_OK
        if not active[i]:
            continue
        if not (math.isfinite(vx[i]) and math.isfinite(vy[i])):
            status[i] = STATUS_NONFINITE
            continue
        gx = _bilinear_at(grad_x, x0, y0, dx, nrows, ncols, x[i], y[i])
        gy = _bilinear_at(grad_y, x0, y0, dx, nrows, ncols, x[i], y[i])
        if math.isnan(gx) or math.isnan(gy):
            if nodata == NODATA_WALL:
                vx[i] = 0.0
                vy[i] = 0.0
                status[i] = STATUS_BLOCKED
            else:
                active[i] = False
                status[i] = STATUS_NODATA
                node[i] = -1
            continue
        agx, agy, cos_t = _bed_gravity(gx, gy, gravity)
        sx = vx[i]
        sy = vy[i]
        s0 = math.sqrt(sx * sx + sy * sy)
        if s0 > 0.0:
            eg = (sx * gx + sy * gy) / s0
            f = 1.0 / math.sqrt(1.0 + eg * eg)
            sx *= f
            sy *= f
        fx = ax[i]
        fy = ay[i]
        gf = (gx * fx + gy * fy) * cos_t * cos_t
        ux = sx + dt * (agx + fx - gx * gf)
        uy = sy + dt * (agy + fy - gy * gf)
        uh = math.sqrt(ux * ux + uy * uy)
        new_vx = 0.0
        new_vy = 0.0
        if uh > 0.0:
            uz = ux * gx + uy * gy
            s_trial = math.sqrt(uh * uh + uz * uz)
            s_new = _friction_speed(
                s_trial, max(h[i], h_min), n[i], tan_icr[i], cos_t, dt, m, gravity
            )
            ux *= s_new / s_trial
            uy *= s_new / s_trial
            new_vx = ux * s_trial / uh
            new_vy = uy * s_trial / uh
        xi = x[i] + dt * ux
        yi = y[i] + dt * uy
        code = STATUS_OK
        if not (math.isfinite(xi) and math.isfinite(yi)):
            code = STATUS_NONFINITE
            new_vx = ux
            new_vy = uy
        elif xi < x0 or yi < y0 or xi > x_max or yi > y_max:
            code = STATUS_LEFT
        elif math.isnan(_bilinear_at(grad_x, x0, y0, dx, nrows, ncols, xi, yi)):
            code = STATUS_BLOCKED if nodata == NODATA_WALL else STATUS_NODATA
        status[i] = code
        if code == STATUS_BLOCKED:
            vx[i] = 0.0
            vy[i] = 0.0
            continue
        vx[i] = new_vx
        vy[i] = new_vy
        x[i] = xi
        y[i] = yi
        if code == STATUS_LEFT or code == STATUS_NODATA:
            active[i] = False
            node[i] = -1
        elif code == STATUS_OK:
            node[i] = _nearest_node_at(x0, y0, dx, nrows, ncols, xi, yi)


class FrozenStep:
    """The frozen kernel step on a private copy of a component's state.

    ``FrozenStep(dipm)`` copies the particle arrays, bed gradient and
    parameters of ``dipm`` (a ``DepthIntegratedParticleMethod``); each call
    of :meth:`step` does what ``bench_kernel.py``'s ``kernel`` did at
    e1be39d: sort into cells, reorder every array, interaction, motion.
    """

    CELL_REACH = (4, 2)

    def __init__(self, dipm):
        p = dipm.particles
        self.arrays = {k: v.copy() for k, v in p.arrays.items()}
        self.spare = {k: np.empty_like(v) for k, v in self.arrays.items()}
        n = p.size
        self.grad = (dipm._grad[0].copy(), dipm._grad[1].copy())
        self.geom = dipm._geom
        self.d_lim = dipm._d_lim
        self.force_coef = dipm._g * dipm._alpha / 3.0 * dipm._k0 / dipm._d0**2
        self.height_coef = 7.0 / (math.pi * self.d_lim**2) / dipm._kappa
        self.gravity = dipm._g
        self.m = dipm._m
        self.ax = np.zeros(n)
        self.ay = np.zeros(n)
        self.cell_of = np.full(n, -1, dtype=np.int64)
        self.cell_sorted = np.full(n, -1, dtype=np.int64)
        self.order = np.zeros(n, dtype=np.int64)
        self.status = np.zeros(n, dtype=np.int64)
        self.cell_start = np.zeros(1, dtype=np.int64)

    def _sort(self):
        a = self.arrays
        xmin, ymin, xmax, ymax = _bounding_box(a["x"], a["y"], a["active"])
        if not math.isfinite(xmin):
            xmin = ymin = xmax = ymax = 0.0
        budget = 4 * a["x"].shape[0] + 4096
        for kx, ky in (self.CELL_REACH, (2, 1), (1, 1)):
            size_x, size_y = self.d_lim / kx, self.d_lim / ky
            ncx = int((xmax - xmin) // size_x) + 1
            ncy = int((ymax - ymin) // size_y) + 1
            ncells = ncx * ncy
            if ncells <= budget:
                break
        if self.cell_start.shape[0] < ncells + 1:
            self.cell_start = np.zeros(2 * ncells + 1, dtype=np.int64)
        _bin_particles(
            a["x"], a["y"], a["active"], xmin, ymin, size_x, size_y, ncx, ncy,
            self.cell_of,
        )  # fmt: skip
        _counting_sort(self.cell_of, ncells, self.cell_start, self.order)
        for name, arr in a.items():
            buf = self.spare[name]
            _gather(arr, self.order, buf)
            a[name], self.spare[name] = buf, arr
        _gather(self.cell_of, self.order, self.cell_sorted)
        return ncx, ncy, kx, ky

    def step(self, dt):
        """One frozen kernel step of ``dt`` seconds."""
        self.sort_and_interaction()
        self.motion(dt)

    def sort_and_interaction(self):
        """The first half of :meth:`step`: cell sort, reorder, pair loop."""
        ncx, ncy, kx, ky = self._sort()
        a = self.arrays
        _pair_interaction_sorted(
            a["x"], a["y"], a["volume"], a["h0"], self.cell_sorted,
            self.cell_start, ncx, ncy, kx, ky, self.d_lim, self.force_coef,
            self.height_coef, self.ax, self.ay, a["h"],
        )  # fmt: skip

    def motion(self, dt):
        """The second half of :meth:`step`: the motion as it was at e1be39d."""
        a = self.arrays
        x0, y0, dx, nrows, ncols = self.geom
        _advance(
            a["x"], a["y"], a["vx"], a["vy"], self.ax, self.ay, a["h"],
            a["manning_n"], a["tan_icr"], a["active"], self.grad[0], self.grad[1],
            x0, y0, dx, nrows, ncols, dt, self.m, self.gravity, 1e-3, 0,
            a["node"], self.status,
        )  # fmt: skip
