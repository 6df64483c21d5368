"""The component against numbers derived by hand (issue: physics verification).

Each expected value comes from the stated equations of the along-bed
formulation (docs/theory.md, "Formulation"), not from the code. A column is a
point mass moving on the bed with along-bed speed ``S``; per unit mass, gravity
along the bed is ``g sin(theta)``, the yield stress ``g cos(theta) tan(i_cr)``
and the Manning term ``g n**2 S**2 / h**(4/3)`` (eq. 4 with ``R_h = h``):

- terminal speed on a uniform slope:
  ``g sin(theta) = g cos(theta) tan(i_cr) + g n**2 v**2 / h**(4/3)``, so
  ``v_t = h**(2/3) sqrt(sin(theta) - cos(theta) tan(i_cr)) / n`` along the
  bed;
- no motion on a bed gentler than ``i_cr``;
- the energy line: with the yield stress alone, ``d(S**2/2) = g dz_drop -
  g cos(theta) tan(i_cr) ds`` and ``cos(theta) ds = dx_h`` (the horizontal
  distance), so a column released from rest stops where its horizontal travel
  is ``H / tan(i_cr)``, ``H`` its drop, whatever the slopes on the way;
- on flat ground with both terms, ``S dS/dx = -(a + b S**2)`` with
  ``a = g tan(i_cr)``, ``b = g n**2 / h**(4/3)``, so a column launched at
  ``v0`` stops after ``ln(1 + b v0**2 / a) / (2 b)`` (with yield stress alone,
  ``v0**2 / (2 a)``).
"""

import math

import numpy as np
import pytest
from landlab import RasterModelGrid

from landlab_dipm import DepthIntegratedParticleMethod
from landlab_dipm.kernels._config import GRAVITY

G = GRAVITY


@pytest.mark.parametrize("theta, duration", [(10.0, 25.0), (20.0, 10.0), (30.0, 10.0)])
def test_terminal_speed_on_uniform_slope(make_plane, make_patch, theta, duration):
    icr, n, h0, d0 = 6.0, 0.1, 1.0, 5.0
    grid = make_plane(shape=(40, 60), dx=10.0, slope_deg=theta)
    patch = make_patch(150.0, 200.0, 60.0, d0, h0)
    # K0 = 0 isolates eq. 4: the lattice then translates rigidly and the
    # interior columns keep h = h0 (see the lattice test below).
    dipm = DepthIntegratedParticleMethod(
        grid,
        manning_n=n,
        critical_angle_deg=icr,
        k0=0.0,
        spacing=d0,
        particles=patch,
        courant=0.2,
    )
    centre = int(np.argmin(np.hypot(patch["x"] - 150.0, patch["y"] - 200.0)))
    dipm.run_one_step(duration)  # at least 6 relaxation times v_t / (g sin - ..)
    k = int(np.flatnonzero(dipm.particles.pid == centre)[0])
    speed = math.hypot(dipm.particles.vx[k], dipm.particles.vy[k])
    t, i = math.radians(theta), math.radians(icr)
    v_t = h0 ** (2 / 3) * math.sqrt(math.sin(t) - math.cos(t) * math.tan(i)) / n
    assert dipm.particles.h[k] == pytest.approx(h0, rel=1e-6)
    assert speed == pytest.approx(v_t, rel=0.02)
    assert abs(dipm.particles.vy[k]) < 1e-9 * speed  # straight down the slope


def test_no_creep_below_critical_angle(make_plane, make_patch):
    d0 = 5.0
    grid = make_plane(shape=(30, 30), dx=10.0, slope_deg=4.0)
    one = {"x": np.array([150.0]), "y": np.array([150.0]), "volume": np.array([40.0])}
    dipm = DepthIntegratedParticleMethod(
        grid, critical_angle_deg=6.0, spacing=d0, particles=one
    )
    dipm.run_one_step(60.0)
    moved = math.hypot(dipm.particles.x[0] - 150.0, dipm.particles.y[0] - 150.0)
    assert moved < 0.01 * d0

    # A lattice column, interaction included, holds too while the pressure at
    # its downslope edge (about 0.49 K0 h0/d0 per unit weight for a lattice at
    # d0) plus sin(4 deg) stays below cos(4 deg) tan(6 deg): h0 = 0.2 m.
    grid = make_plane(shape=(30, 30), dx=10.0, slope_deg=4.0)
    patch = make_patch(150.0, 150.0, 30.0, d0, 0.2)
    dipm = DepthIntegratedParticleMethod(
        grid, critical_angle_deg=6.0, spacing=d0, particles=patch
    )
    dipm.run_one_step(60.0)
    shift = np.hypot(
        dipm.particles.x.mean() - patch["x"].mean(),
        dipm.particles.y.mean() - patch["y"].mean(),
    )
    assert shift < 0.01 * d0


@pytest.mark.parametrize("v0, icr", [(10.0, 10.0), (6.0, 6.0)])
def test_stopping_distance_with_yield_stress_only(make_plane, v0, icr):
    grid = make_plane(shape=(10, 40), dx=10.0, slope_deg=0.0)
    one = {"x": np.array([50.0]), "y": np.array([45.0]), "volume": np.array([40.0])}
    dipm = DepthIntegratedParticleMethod(
        grid, manning_n=1e-6, critical_angle_deg=icr, particles=one, courant=0.1
    )
    dipm.particles.vx[0] = v0
    dipm.run_until_rest(max_time=60.0)
    expected = v0**2 / (2 * G * math.tan(math.radians(icr)))
    assert dipm.at_rest
    assert dipm.particles.x[0] - 50.0 == pytest.approx(expected, rel=0.03)
    assert dipm.particles.y[0] == 45.0


def _kinked_slope(theta_deg, h_drop, dx=5.0):
    """A plane at ``theta`` falling along +x onto flat ground; release point.

    The release point lies ``h_drop`` above the flat, on the plane, well
    inside the grid; the flat runs far enough for the longest reach.
    """
    t = math.tan(math.radians(theta_deg))
    x_release = 50.0
    x_kink = x_release + h_drop / t
    length = x_kink + h_drop / math.tan(math.radians(ICR_ENERGY)) + 200.0
    ncols = int(length // dx) + 1
    grid = RasterModelGrid((9, ncols), xy_spacing=dx)
    x = grid.x_of_node
    z = np.maximum(x_kink - x, 0.0) * t
    grid.add_field("topographic__elevation", z, at="node")
    return grid, x_release


ICR_ENERGY = 8.0


@pytest.mark.parametrize("theta", [10.0, 20.0, 30.0, 40.0])
def test_energy_line_reach_onto_flat_ground(theta):
    # One column, yield stress only (n -> 0): released from rest H = 20 m
    # above flat ground, its horizontal travel is H / tan(i_cr) (module
    # docstring), 142.3 m for i_cr = 8 deg, on any slope.
    h_drop = 20.0
    grid, x_release = _kinked_slope(theta, h_drop)
    one = {
        "x": np.array([x_release]),
        "y": np.array([20.0]),
        "volume": np.array([10.0]),
    }
    dipm = DepthIntegratedParticleMethod(
        grid,
        manning_n=1e-6,
        critical_angle_deg=ICR_ENERGY,
        particles=one,
        courant=0.1,
        dt_max=0.05,
    )
    dipm.run_until_rest(max_time=300.0)
    reach = dipm.particles.x[0] - x_release
    expected = h_drop / math.tan(math.radians(ICR_ENERGY))
    assert dipm.at_rest
    assert reach == pytest.approx(expected, rel=0.02)
    assert dipm.particles.y[0] == pytest.approx(20.0, abs=1e-9)


@pytest.mark.parametrize("v0, icr, n", [(10.0, 6.0, 0.05), (6.0, 10.0, 0.1)])
def test_stopping_distance_with_manning_and_yield_on_flat_ground(
    make_plane, v0, icr, n
):
    # a = g tan(i_cr), b = g n^2 / h^(4/3) with h the column's own height
    # (an isolated column: its kernel estimate, constant while it is alone).
    grid = make_plane(shape=(10, 40), dx=10.0, slope_deg=0.0)
    one = {"x": np.array([50.0]), "y": np.array([45.0]), "volume": np.array([40.0])}
    dipm = DepthIntegratedParticleMethod(
        grid, manning_n=n, critical_angle_deg=icr, particles=one, courant=0.05
    )
    h = float(dipm.particles.h[0])
    dipm.particles.vx[0] = v0
    dipm.run_until_rest(max_time=60.0)
    a = G * math.tan(math.radians(icr))
    b = G * n**2 / h ** (4.0 / 3.0)
    expected = math.log(1.0 + b * v0**2 / a) / (2.0 * b)
    assert 0.2 < b * v0**2 / a  # Manning matters: not the yield-only case
    assert dipm.at_rest
    assert dipm.particles.h[0] == pytest.approx(h, rel=1e-12)
    assert dipm.particles.x[0] - 50.0 == pytest.approx(expected, rel=0.03)
