"""The time integration: a variable-step leapfrog (kernels/motion.py).

Truth derived by hand. A column alone on a plane of inclination ``theta``
(no neighbour, so no pair force) with Coulomb friction ``tan(i_cr)`` and
Manning's term negligible (``n = 1e-6``) has the constant along-bed
acceleration ``a = g (sin(theta) - cos(theta) tan(i_cr))``, horizontally
``a cos(theta)``. From rest it is at ``x0 + a cos(theta) t**2 / 2``.

The leapfrog kicks the velocity over ``k_n = (dt_(n-1) + dt_n) / 2`` (the
first kick ``dt_0 / 2``) and moves with it over ``dt_n``. By induction the
velocity after kick ``n`` is ``a (t_n + t_(n+1)) / 2`` (the exact velocity
at the middle of step ``n``), so ``x_(n+1) - x_n = a (t_(n+1)**2 - t_n**2)
/ 2``: the position is exact at every step boundary, whatever the sequence
of step lengths. Semi-implicit Euler (kick over ``dt_n``) leads by ``a t
dt / 2`` instead, and its lead changes whenever ``dt`` does.

The component's steps here vary: the CFL limit shortens them as the column
speeds up, and each ``run_one_step`` ends on a short remainder step.
"""

import math

import numpy as np
import pytest

from landlab_dipm import DepthIntegratedParticleMethod
from landlab_dipm.kernels._config import GRAVITY


@pytest.mark.parametrize("theta", [10.0, 30.0])
def test_position_exact_under_constant_acceleration_with_varying_steps(
    make_plane, theta
):
    icr = 6.0
    grid = make_plane(shape=(20, 400), dx=10.0, slope_deg=theta)
    one = {"x": np.array([100.0]), "y": np.array([100.0]), "volume": np.array([50.0])}
    dipm = DepthIntegratedParticleMethod(
        grid,
        manning_n=1e-6,
        critical_angle_deg=icr,
        spacing=5.0,
        particles=one,
        courant=0.3,
    )
    t, i = math.radians(theta), math.radians(icr)
    a_h = GRAVITY * (math.sin(t) - math.cos(t) * math.tan(i)) * math.cos(t)
    lengths = set()
    for chunk in (0.37, 1.91, 1.5, 2.13, 1.77):
        steps_before = dipm.n_steps
        dipm.run_one_step(chunk)
        lengths.add(dipm.n_steps - steps_before)
        want = 100.0 + 0.5 * a_h * dipm.time**2
        assert dipm.particles.x[0] == pytest.approx(want, rel=1e-8)
    assert dipm.particles.y[0] == pytest.approx(100.0, abs=1e-9)
    assert dipm.particles.x[0] > 100.0 + 10.0  # it went a long way
    assert len(lengths) > 1  # the chunks took different numbers of steps
