"""Stable explicit time step.

Two limits, the smaller wins; each bounds what can travel in one step to a
fraction ``C`` (``courant``) of the particle spacing ``d0``:

* advection (CFL): the displacement of a column over the step,
  ``dt |v + dt_k a|`` with the kick ``dt_k = (dt_prev + dt) / 2`` of the
  leapfrog (:mod:`.motion`), must not exceed ``C d0`` for any column:
  ``dt max|v| + dt dt_k max|a| <= C d0``, where ``max|a|`` bounds the
  acceleration (gravity plus the interaction just computed), so no column
  moves more than a fraction ``C`` of the spacing per step whatever it meets
  on the way (friction only slows it);
* the pair springs: eq. 3 is a linear spring of stiffness
  ``k = g (alpha/3) K0 max(h0) / d0**2`` per unit mass and neighbour; with at
  most ``N_nb`` neighbours the fastest oscillation has
  ``omega**2 = N_nb k``, and no wave through the columns travels faster than
  ``d0 omega / 2`` (a chain of springs: ``omega = 2 sqrt(k)`` at most, group
  velocity ``d0 sqrt(k)`` at most). The step holds that wave to ``C d0`` too:
  ``dt <= 2 C / omega``, so ``omega dt <= 0.5`` at the default ``C``, a
  quarter of the leapfrog's stability limit ``omega dt < 2`` (12.6 steps per
  period of the fastest oscillation).

There is no shallow-water wave term ``sqrt(g h)``: no explicit force of the
model depends on the current column height ``h`` (eq. 3 pushes with the
initial height ``h0``; ``h`` enters only the implicit friction), so pressure
travels at the pair springs' speed, which the second limit bounds
(docs/theory.md, "Time step", with the runs that show the results unchanged
without the term and with the spring limit at ``2 C / omega`` rather than
``C / omega``). Friction is implicit (:mod:`.bed_friction`) and sets no
limit.
"""

import math

import numpy as np
from numba import njit, prange

__all__ = ["max_acceleration", "max_speed", "stable_time_step"]

#: Particles per chunk of the parallel maxima (a fixed split, so the result
#: does not depend on the thread count; maxima are exact in any order).
_CHUNK = 16384

#: Neighbour count within ``d_lim = 2 d0`` of a lattice compressed to
#: ``d = 0.8 d0``, a safe upper bound for the stiffness limit.
N_NEIGHBOURS_MAX = 24


@njit(cache=True, inline="always")
def _chunk_max_norm2(ux, uy, active, lo, hi):
    """Largest ``ux**2 + uy**2`` of the active particles ``lo..hi-1`` (0 if none)."""
    top = 0.0
    for i in range(lo, hi):
        if active[i]:
            s = ux[i] * ux[i] + uy[i] * uy[i]
            if s > top:
                top = s
    return top


@njit(cache=True, parallel=True)
def _max_accel(ax, ay, active):
    n = ax.shape[0]
    nchunks = (n + _CHUNK - 1) // _CHUNK
    part = np.zeros(max(nchunks, 1))
    for b in prange(nchunks):
        lo, hi = b * _CHUNK, min(n, (b + 1) * _CHUNK)
        part[b] = _chunk_max_norm2(ax, ay, active, lo, hi)
    return math.sqrt(part.max())


def max_acceleration(ax, ay, active):
    """Largest acceleration magnitude among active particles.

    Examples
    --------
    >>> import numpy as np
    >>> float(max_acceleration(np.array([3.0]), np.array([4.0]), np.array([True])))
    5.0
    """
    return _max_accel(ax, ay, active)


@njit(cache=True, parallel=True)
def _max_speed(vx, vy, active):
    n = vx.shape[0]
    nchunks = (n + _CHUNK - 1) // _CHUNK
    part = np.zeros(max(nchunks, 1))
    for b in prange(nchunks):
        lo, hi = b * _CHUNK, min(n, (b + 1) * _CHUNK)
        part[b] = _chunk_max_norm2(vx, vy, active, lo, hi)
    return math.sqrt(part.max())


def max_speed(vx, vy, active):
    """Largest speed among active particles.

    Examples
    --------
    >>> import numpy as np
    >>> float(max_speed(np.array([3.0, 9.0]), np.array([4.0, 0.0]),
    ...                 np.array([True, False])))
    5.0
    """
    return float(_max_speed(vx, vy, active))


def stable_time_step(
    vmax,
    *,
    d0,
    h0_max,
    k0,
    alpha,
    gravity,
    courant=0.25,
    dt_max=1.0,
    amax=0.0,
    dt_previous=0.0,
):
    """Largest stable step (s) for the current state.

    Parameters
    ----------
    vmax : float
        Largest speed (m/s).
    amax : float
        Bound on the acceleration magnitude (m s-2) over the step.
    dt_previous : float
        Length of the previous step (s; 0 before the first): the step's kick
        is ``(dt_previous + dt) / 2``.

    Examples
    --------
    >>> dt = stable_time_step(10.0, d0=5.0, h0_max=0.0, k0=1.0, alpha=0.6,
    ...                       gravity=9.81, courant=0.5, dt_max=1.0)
    >>> round(dt, 6)
    0.25
    """
    dt = dt_max
    reach = courant * d0
    if amax > 0.0:
        # positive root of (amax / 2) dt^2 + (vmax + amax dt_previous / 2) dt
        # - reach = 0
        b = vmax + 0.5 * amax * dt_previous
        dt = min(dt, 2.0 * reach / (b + math.sqrt(b * b + 2.0 * amax * reach)))
    elif vmax > 0.0:
        dt = min(dt, reach / vmax)
    stiffness = gravity * alpha / 3.0 * k0 * h0_max / d0**2
    if stiffness > 0.0:
        dt = min(dt, 2.0 * courant / math.sqrt(N_NEIGHBOURS_MAX * stiffness))
    return float(dt)
