import math

import numpy as np
import pytest

from landlab_dipm.kernels.time_step import N_NEIGHBOURS_MAX, stable_time_step


def test_cfl_limit():
    dt = stable_time_step(
        8.0,
        d0=5.0,
        h0_max=0.0,
        k0=1.0,
        alpha=0.6,
        gravity=9.0,
        courant=0.5,
        dt_max=10.0,
    )
    assert dt == pytest.approx(0.5 * 5.0 / 8.0)


def test_stiffness_limit():
    dt = stable_time_step(
        0.0,
        d0=2.0,
        h0_max=4.0,
        k0=1.0,
        alpha=0.6,
        gravity=10.0,
        courant=0.5,
        dt_max=10.0,
    )
    k = 10.0 * 0.2 * 4.0 / 4.0
    assert dt == pytest.approx(2 * 0.5 / math.sqrt(N_NEIGHBOURS_MAX * k))


def test_at_rest_uses_dt_max():
    assert (
        stable_time_step(
            0.0, d0=1.0, h0_max=0.0, k0=0.0, alpha=0.6, gravity=9.8, dt_max=0.7
        )
        == 0.7
    )


@pytest.mark.parametrize("dt_previous", [0.0, 0.1, 0.4])
def test_acceleration_limit_bounds_the_leapfrog_displacement(dt_previous):
    """A column at speed ``v`` kicked by ``a`` over ``(dt_prev + dt) / 2``
    moves ``dt (v + a (dt_prev + dt) / 2)``; the step makes that exactly
    ``C d0`` (here: v 4, a 10, C d0 = 0.5 * 2 = 1 m; no stiffness).
    """
    dt = stable_time_step(
        4.0, d0=2.0, h0_max=0.0, k0=0.0, alpha=0.6, gravity=9.8,
        courant=0.5, dt_max=10.0, amax=10.0, dt_previous=dt_previous,
    )  # fmt: skip
    assert dt * (4.0 + 10.0 * 0.5 * (dt_previous + dt)) == pytest.approx(1.0)


def test_the_lattice_wave_moves_no_farther_per_step_than_a_column_may():
    """The fastest wave of a chain of columns joined by eq. 3's springs.

    A chain of spacing ``d`` and spring ``k`` per unit mass has the modes
    ``omega(q) = 2 sqrt(k) |sin(q d / 2)|`` and the group velocity
    ``d sqrt(k) cos(q d / 2) <= d sqrt(k)``. With the spring limit
    ``dt <= 2 C / sqrt(N k)`` a wave crosses at most ``2 C d / sqrt(N)`` per
    step, within the ``C d0`` the advection limit grants a column (here
    ``d = 0.8 d0``, the compressed lattice of ``N_NEIGHBOURS_MAX``), and
    ``omega dt`` stays a quarter of the leapfrog's limit 2.
    """
    d0, h0, g = 5.0, 10.0, 9.81
    k = g * 0.6 / 3.0 * 0.5 * h0 / d0**2
    dt = stable_time_step(
        0.0, d0=d0, h0_max=h0, k0=0.5, alpha=0.6, gravity=g, courant=0.25,
        dt_max=10.0,
    )  # fmt: skip
    q = np.linspace(1e-6, math.pi / (0.8 * d0), 2001)
    group = 0.8 * d0 * math.sqrt(k) * np.cos(q * 0.8 * d0 / 2.0)
    assert group.max() * dt <= 0.25 * d0 + 1e-12
    assert math.sqrt(N_NEIGHBOURS_MAX * k) * dt == pytest.approx(0.5)
