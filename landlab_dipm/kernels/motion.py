"""One step of the particle equations of motion (paper eq. 1): a leapfrog.

The formulation is along the bed (docs/theory.md, "Formulation"): the stored
velocity ``(vx, vy)`` of a column has the heading of its horizontal motion and
the magnitude of its speed along the bed, ``S``. A step of length ``dt``
after one of length ``dt_prev`` kicks the velocity over
``dt_k = (dt_prev + dt) / 2`` and then moves the column over ``dt`` (the
variable-step leapfrog: the stored velocity lives half a step behind the
position; the first step from rest kicks over ``dt / 2``). Per particle:

1. the horizontal velocity ``u = (vx, vy) / sqrt(1 + (e . G)^2)`` (``e`` the
   unit heading, ``G`` the bed gradient at the column);
2. the trial velocity ``u* = u + dt_k M^-1 (F_int - g G)`` with the inverse
   bed metric ``M^-1`` (:mod:`.gravity`): bed-parallel gravity and the pair
   interaction ``F_int`` (:mod:`.interaction`);
3. bed friction (:mod:`.bed_friction`) applied implicitly over ``dt_k`` to the
   along-bed trial speed ``S* = sqrt(|u*|^2 + (u* . G)^2)``, giving ``S'``;
4. ``x += dt u* S'/S*``; the stored velocity becomes the heading of ``u*``
   with magnitude ``S'``.

With a constant step this is semi-implicit (symplectic) Euler, which holds
the energy of a point mass in a fixed potential to ``O(dt)`` without drift
and so ends a run from rest to rest at the right place. With the step set by
the CFL limit, ``dt`` follows the speed; kicking over ``dt`` itself then
shifts the balance by ``(S dV/ds) d(dt) / 2`` at every change of ``dt`` and
the energy line's reach comes out short by an amount first order in ``dt``
(measured -0.029 m at AvaFrame's step); the kick over ``dt_k`` removes that
(docs/theory.md, "Eq. 1"). Friction acts inside the kick, before the move, so
a column the yield stress holds does not move at all.

Because the along-bed speed is what is stored, it carries through a change of
slope unchanged (no curvature term): the work of the yield stress over an
along-bed distance ``ds`` is ``g cos(theta) tan(i_cr) ds = g tan(i_cr) dx_h``,
so a column obeys the energy line (horizontal reach = drop / tan(i_cr)).

A particle that leaves the node extent is deactivated (``STATUS_LEFT``). At
ground with no elevation (NaN) the ``nodata`` policy decides: ``NODATA_SINK``
deactivates the column (``STATUS_NODATA``), ``NODATA_WALL`` keeps it where it
was and stops it (``STATUS_BLOCKED``). Non-finite state is found by
:func:`find_nonfinite`, a separate pass compiled without fast-math.
"""

import math

import numpy as np
from numba import njit, prange

from ._config import FASTMATH
from .bed_friction import friction_speed
from .gravity import bed_gravity
from .interpolate import bilinear_at, nearest_node_at

__all__ = [
    "advance",
    "find_nonfinite",
    "NODATA_SINK",
    "NODATA_WALL",
    "STATUS_OK",
    "STATUS_LEFT",
    "STATUS_NONFINITE",
    "STATUS_NODATA",
    "STATUS_BLOCKED",
]

STATUS_OK = 0
#: Left the node extent (outflow over the grid edge).
STATUS_LEFT = 1
STATUS_NONFINITE = 2
#: Reached ground with no elevation and was removed (outflow into no-data).
STATUS_NODATA = 3
#: Stopped at the edge of ground with no elevation (``NODATA_WALL``).
STATUS_BLOCKED = 4

NODATA_SINK = 0
NODATA_WALL = 1


@njit(cache=True, parallel=True, fastmath=FASTMATH)
def _advance(
    x, y, vx, vy, ax, ay, h, n, tan_icr, active, grad_x, grad_y,
    x0, y0, dx, nrows, ncols, dt, dt_kick, m, gravity, h_min, nodata,
    has_nodata, node, status,
):  # fmt: skip
    x_max = x0 + (ncols - 1) * dx
    y_max = y0 + (nrows - 1) * dx
    for i in prange(x.shape[0]):
        status[i] = STATUS_OK
        if not active[i]:
            continue
        if not (math.isfinite(vx[i]) and math.isfinite(vy[i])):
            status[i] = STATUS_NONFINITE  # left as it is for the report
            continue
        gx = bilinear_at(grad_x, x0, y0, dx, nrows, ncols, x[i], y[i])
        gy = bilinear_at(grad_y, x0, y0, dx, nrows, ncols, x[i], y[i])
        if math.isnan(gx) or math.isnan(gy):
            # Only a column placed on no-data ground gets here (the checks
            # below stop or remove a column before it steps onto it).
            if nodata == NODATA_WALL:
                vx[i] = 0.0
                vy[i] = 0.0
                status[i] = STATUS_BLOCKED
            else:
                active[i] = False
                status[i] = STATUS_NODATA
                node[i] = -1
            continue
        agx, agy, cos_t = bed_gravity(gx, gy, gravity)
        # 1. horizontal velocity from the stored along-bed velocity
        sx = vx[i]
        sy = vy[i]
        s0 = math.sqrt(sx * sx + sy * sy)
        if s0 > 0.0:
            eg = (sx * gx + sy * gy) / s0
            f = 1.0 / math.sqrt(1.0 + eg * eg)
            sx *= f
            sy *= f
        # 2. trial velocity: gravity along the bed, interaction through M^-1,
        # over the kick dt_kick
        fx = ax[i]
        fy = ay[i]
        gf = (gx * fx + gy * fy) * cos_t * cos_t
        ux = sx + dt_kick * (agx + fx - gx * gf)
        uy = sy + dt_kick * (agy + fy - gy * gf)
        # 3. bed friction on the along-bed speed
        uh = math.sqrt(ux * ux + uy * uy)
        new_vx = 0.0
        new_vy = 0.0
        if uh > 0.0:
            uz = ux * gx + uy * gy
            s_trial = math.sqrt(uh * uh + uz * uz)
            s_new = friction_speed(
                s_trial, max(h[i], h_min), n[i], tan_icr[i], cos_t, dt_kick, m, gravity
            )
            ux *= s_new / s_trial
            uy *= s_new / s_trial
            new_vx = ux * s_trial / uh
            new_vy = uy * s_trial / uh
        # 4. move, unless the step ends on no-data ground behind a wall
        xi = x[i] + dt * ux
        yi = y[i] + dt * uy
        code = STATUS_OK
        if not (math.isfinite(xi) and math.isfinite(yi)):
            code = STATUS_NONFINITE  # the state is kept for the report
            new_vx = ux
            new_vy = uy
        elif xi < x0 or yi < y0 or xi > x_max or yi > y_max:
            code = STATUS_LEFT
        elif has_nodata and math.isnan(
            bilinear_at(grad_x, x0, y0, dx, nrows, ncols, xi, yi)
        ):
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
            node[i] = nearest_node_at(x0, y0, dx, nrows, ncols, xi, yi)


@njit(cache=True)
def _find_nonfinite(x, y, vx, vy, active, status):
    first = -1
    for i in range(x.shape[0]):
        if active[i] and not (
            math.isfinite(x[i])
            and math.isfinite(y[i])
            and math.isfinite(vx[i])
            and math.isfinite(vy[i])
        ):
            status[i] = STATUS_NONFINITE
            if first < 0:
                first = i
    return first


def find_nonfinite(x, y, vx, vy, active, *, status):
    """Flag active particles with non-finite state; return the first or -1.

    Compiled without fast-math, so the test cannot be optimised away (the
    step itself runs with fast-math, see :mod:`._config`).

    Examples
    --------
    >>> import numpy as np
    >>> st = np.zeros(3, np.int64)
    >>> find_nonfinite(np.array([0.0, np.nan, 1.0]), np.zeros(3), np.zeros(3),
    ...                np.array([0.0, 0.0, np.inf]), np.ones(3, bool), status=st)
    1
    >>> st.tolist()
    [0, 2, 2]
    """
    return int(_find_nonfinite(x, y, vx, vy, active, status))


def advance(
    x,
    y,
    vx,
    vy,
    *,
    accel,
    h,
    n,
    tan_icr,
    active,
    bed_gradient,
    grid_geometry,
    dt,
    dt_kick=None,
    m=0.0,
    gravity=9.80665,
    h_min=1e-3,
    nodata=NODATA_SINK,
    has_nodata=True,
    node=None,
    status=None,
):
    """Advance particles in place: a kick over ``dt_kick``, a move over ``dt``.

    Parameters
    ----------
    x, y, vx, vy : ndarray of float
        Position (m) and along-bed velocity (m/s: the heading of the
        horizontal motion, the magnitude of the speed along the bed);
        updated in place.
    accel : tuple of ndarray
        ``(ax, ay)`` interaction acceleration (m s-2).
    h : ndarray of float
        Column height (m).
    n, tan_icr : ndarray of float
        Manning's ``n`` and ``tan(i_cr)`` per particle.
    active : ndarray of bool
        Particles in the flow; cleared for those that leave.
    bed_gradient : tuple of ndarray
        ``(dz/dx, dz/dy)`` at node.
    grid_geometry : tuple
        ``(x0, y0, dx, nrows, ncols)``.
    dt : float
        Time step (s): the move.
    dt_kick : float, optional
        Time over which gravity, the interaction and friction act (s):
        ``(dt_prev + dt) / 2`` in a leapfrog run, ``dt / 2`` for its first
        step; ``dt`` (the default) makes the step semi-implicit Euler.
    m, gravity, h_min : float
        As in :func:`~landlab_dipm.kernels.bed_friction.apply_bed_friction`.
    nodata : int
        ``NODATA_SINK`` (remove columns that reach ground with no elevation)
        or ``NODATA_WALL`` (stop them at its edge).
    has_nodata : bool, optional
        Whether any node of ``bed_gradient`` is NaN. ``False`` skips the
        test of the ground where each move ends (a fifth of the pass); the
        result is the same when it is true.
    node, status : ndarray of int64, optional
        Outputs: nearest node, and ``STATUS_*`` code of every particle.

    Returns
    -------
    node, status : ndarray of int64

    Examples
    --------
    A frictionless column on a plane of slope 1 gains ``dt g sin(45 deg)`` of
    along-bed speed, of which ``cos(45 deg)`` is horizontal:

    >>> import numpy as np
    >>> z = np.add.outer(np.zeros(3), -np.arange(3.0)).ravel()  # z = -x
    >>> from landlab_dipm.kernels.gravity import node_gradient
    >>> grad = node_gradient(z, (3, 3), 1.0)
    >>> x, y, vx, vy = (np.array([v]) for v in (0.5, 1.0, 0.0, 0.0))
    >>> one = np.ones(1)
    >>> node, status = advance(
    ...     x, y, vx, vy, accel=(0 * one, 0 * one), h=one, n=1e-9 * one,
    ...     tan_icr=0 * one, active=np.ones(1, bool), bed_gradient=grad,
    ...     grid_geometry=(0.0, 0.0, 1.0, 3, 3), dt=0.1, gravity=10.0)
    >>> round(float(vx[0]), 6), int(status[0])
    (0.707107, 0)
    >>> round(float(x[0] - 0.5), 6)  # dt * 0.707107 * cos(45 deg)
    0.05
    """
    npart = x.shape[0]
    if node is None:
        node = np.full(npart, -1, dtype=np.int64)
    if status is None:
        status = np.zeros(npart, dtype=np.int64)
    x0, y0, dx, nrows, ncols = grid_geometry
    _advance(
        x, y, vx, vy, accel[0], accel[1], h, n, tan_icr, active,
        bed_gradient[0], bed_gradient[1], x0, y0, dx, nrows, ncols,
        dt, dt if dt_kick is None else dt_kick, m, gravity, h_min, int(nodata),
        bool(has_nodata), node, status,
    )  # fmt: skip
    return node, status
