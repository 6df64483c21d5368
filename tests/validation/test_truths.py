"""The misspecified suite's hidden physics (validation/truths.py), checked
against numbers worked out by hand from each class's formula, and its
bookkeeping against conservation of mass and momentum."""

import math

import numpy as np
import pytest
from landlab import RasterModelGrid

from landlab_dipm.particles import ParticleState
from validation.truths import ClassFriction, FastScour, WetRoots, WetSoftening


def _grid(**layers):
    grid = RasterModelGrid((3, 3), xy_spacing=10.0)
    for name, values in layers.items():
        grid.add_field(f"covariate__{name}", np.asarray(values, float), at="node")
    return grid


def _columns(n, nodes, *, manning_n=0.1, tan_icr=0.2, volume=10.0, h=1.0):
    p = ParticleState.create(
        np.zeros(n),
        np.zeros(n),
        np.full(n, volume),
        np.full(n, h),
        manning_n=manning_n,
        tan_icr=tan_icr,
    )
    p.node[:] = nodes
    p.h[:] = h
    return p


def test_wet_softening_follows_its_ramp():
    # reduction 0.5 between wetness 0.4 and 0.9: at 0.65 the ramp is 0.5, so
    # tan(i_cr) = 0.2 (1 - 0.5 * 0.5) = 0.15; at 1.0: 0.2 * 0.5 = 0.1
    grid = _grid(wetness=[0.2, 0.65, 1.0, 0.4, 0.9, 0.0, 0.0, 0.0, np.nan])
    p = _columns(6, [0, 1, 2, 4, 8, -1])
    effect = WetSoftening(reduction=0.5, low=0.4, high=0.9)
    effect.setup(grid, p)
    effect.update(grid, p, 0.1)
    np.testing.assert_allclose(p.tan_icr, [0.2, 0.15, 0.1, 0.1, 0.2, 0.2])
    # back on dry ground, the column is strong again at once
    p.node[:] = 0
    effect.update(grid, p, 0.1)
    np.testing.assert_allclose(p.tan_icr, 0.2)


def test_class_friction_sets_n_for_every_class():
    grid = _grid(landcover=[1, 2, 3, 4, 5, 1, 1, 1, 1])
    p = _columns(6, [0, 1, 2, 3, 4, -1])
    effect = ClassFriction(factors={1: 2.5, 2: 0.7, 3: 0.4, 4: 1.0})
    effect.setup(grid, p)
    effect.update(grid, p, 0.1)
    # 0.1 times 2.5, 0.7, 0.4, 1.0; class 5 is not listed, off the grid: 1
    np.testing.assert_allclose(p.manning_n, [0.25, 0.07, 0.04, 0.1, 0.1, 0.1])


def test_wet_roots_needs_both_layers():
    # reduction 0.6, ramp 0.3-0.8: wetness 0.55 gives 0.5. Forest keeps 0.15
    # of the softening: 1 - 0.6 * 0.15 * 0.5 = 0.955; a field all of it:
    # 1 - 0.6 * 0.5 = 0.7; dry forest and dry field: 1
    grid = _grid(
        wetness=[0.55, 0.55, 0.1, 0.1, 0, 0, 0, 0, 0],
        landcover=[1, 3, 1, 3, 1, 1, 1, 1, 1],
    )
    p = _columns(4, [0, 1, 2, 3], tan_icr=0.2)
    effect = WetRoots(reduction=0.6, low=0.3, high=0.8, shares={1: 0.15, 3: 1.0})
    effect.setup(grid, p)
    effect.update(grid, p, 0.1)
    np.testing.assert_allclose(p.tan_icr, 0.2 * np.array([0.955, 0.7, 1.0, 1.0]))


def test_fast_scour_keeps_mass_and_momentum():
    # one column, V 10 m3, h 1 m, at 6 m/s; threshold 4 m/s, rate 0.05:
    # dV = 0.05 (6 - 4) (10 / 1) 1 s = 1 m3, from 0.5 m of soil on 100 m2;
    # momentum 10 * 6 = 60 is kept: v = 60 / 11
    grid = _grid(soil_depth=np.full(9, 0.5))
    p = _columns(2, [0, 1])
    p.vx[:] = [6.0, 3.0]  # the second is below the threshold
    effect = FastScour(rate=0.05, speed=4.0)
    effect.setup(grid, p)
    effect.update(grid, p, 1.0)
    assert p.volume.tolist() == pytest.approx([11.0, 10.0])
    assert p.vx.tolist() == pytest.approx([60.0 / 11.0, 3.0])
    assert float(p.volume[0] * p.vx[0]) == pytest.approx(60.0)
    assert p.h0[0] == pytest.approx(1.1)  # the height scale grows with V
    assert effect.scoured == pytest.approx(1.0)
    assert effect._soil[0] == pytest.approx(0.49)


def test_fast_scour_shares_what_the_node_holds():
    # two columns on one node each ask 1 m3; the node holds 0.004 m * 100 m2
    # = 0.4 m3: each gets 0.2 and the soil is gone
    grid = _grid(soil_depth=np.full(9, 0.004))
    p = _columns(2, [4, 4])
    p.vy[:] = 6.0
    effect = FastScour(rate=0.05, speed=4.0)
    effect.setup(grid, p)
    effect.update(grid, p, 1.0)
    assert p.volume.tolist() == pytest.approx([10.2, 10.2])
    assert effect._soil[4] == pytest.approx(0.0, abs=1e-15)
    effect.update(grid, p, 1.0)  # nothing left to scour
    assert p.volume.tolist() == pytest.approx([10.2, 10.2])


@pytest.fixture(scope="module")
def scour_run():
    from landlab_dipm.synthetic import make_synthetic_area, truth_run

    area = make_synthetic_area((60, 60), 10.0, seed=3, n_failures=3)
    effect = FastScour(rate=0.05, speed=2.0)
    _, model = truth_run(area, effects=[effect], return_model=True, max_time=600.0)
    return model, effect


def test_fast_scour_in_a_run_balances_the_books(scour_run):
    """In a whole run the component's books hold the scoured volume:
    released + entrained = deposited + moving + outflow, to round-off."""
    model, effect = scour_run
    mb = model.mass_balance()
    assert effect.scoured > 0.0
    assert mb["entrained_m3"] == pytest.approx(effect.scoured, rel=1e-9)
    assert abs(mb["relative_residual"]) < 1e-9
    assert math.isfinite(mb["deposited_m3"])
