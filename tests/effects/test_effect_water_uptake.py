"""WaterUptake: water content over wet ground, lower tan(i_cr)."""

import math

import numpy as np
import pytest

from landlab_dipm import DepthIntegratedParticleMethod
from landlab_dipm.effects import WaterUptake


def _resting_columns(make_plane, make_patch, wet_x, **cov):
    """Flat ground, K0 = 0: columns never move; wet where x >= wet_x."""
    grid = make_plane(shape=(10, 20), dx=10.0, slope_deg=0.0)
    x = grid.x_of_node
    grid.add_field("covariate__landcover", np.where(x >= wet_x, 4.0, 3.0))
    grid.add_field("covariate__wetness", np.clip(x / 190.0, 0.0, 1.0))
    patch = make_patch(95.0, 45.0, 40.0, 5.0, 1.0)
    return grid, patch


@pytest.mark.parametrize(
    "params",
    [
        {"rate": 0.05, "reduction": 0.6},
        {"covariate": "wetness", "threshold": 100.0 / 190.0, "rate": 0.2},
    ],
)
def test_water_follows_exponential_uptake_over_a_wet_strip(
    make_plane, make_patch, params
):
    grid, patch = _resting_columns(make_plane, make_patch, wet_x=100.0)
    effect = WaterUptake(**params)
    dipm = DepthIntegratedParticleMethod(
        grid,
        critical_angle_deg=6.0,
        k0=0.0,
        spacing=5.0,
        particles=patch,
        effects=[effect],
        dt_max=0.5,
    )
    p = dipm.particles
    rate = effect.params["rate"]
    for t_end in (5.0, 20.0, 40.0):
        dipm.run_one_step(t_end - dipm.time)
        # Particles are reordered now and then: read the arrays afresh.
        wet = grid.x_of_node[p.node] >= 100.0
        assert wet.any() and (~wet).any()
        # update() ran before every step, so the water has seen the whole time.
        expected = 1.0 - math.exp(-rate * dipm.time)
        np.testing.assert_allclose(p.water[wet], expected, rtol=0.01)
        np.testing.assert_array_equal(p.water[~wet], 0.0)
    reduction = effect.params["reduction"]
    np.testing.assert_allclose(
        p.tan_icr, math.tan(math.radians(6.0)) * (1.0 - reduction * p.water)
    )


def test_exact_at_any_time_step(make_plane):
    grid = make_plane(shape=(3, 3), dx=10.0)
    grid.add_field("covariate__landcover", np.full(9, 4.0))
    for dt in (0.01, 1.0, 7.0):
        from landlab_dipm.particles import ParticleState

        p = ParticleState.create(
            np.zeros(1), np.zeros(1), np.ones(1), np.ones(1), manning_n=0.1, tan_icr=0.2
        )
        effect = WaterUptake(rate=0.1, reduction=1.0)
        effect.setup(grid, p)
        p.node[:] = 4
        for _ in range(round(14.0 / dt)):
            effect.update(grid, p, dt)
        assert p.water[0] == pytest.approx(1.0 - math.exp(-1.4), rel=1e-9)
        assert p.tan_icr[0] == pytest.approx(0.2 * math.exp(-1.4), rel=1e-9)


def test_drying_only_with_a_dry_rate(make_plane):
    from landlab_dipm.particles import ParticleState

    grid = make_plane(shape=(3, 3), dx=10.0)
    grid.add_field("covariate__landcover", np.full(9, 3.0))
    for dry_rate, expected in ((0.0, 0.5), (0.1, 0.5 * math.exp(-1.0))):
        p = ParticleState.create(
            np.zeros(1), np.zeros(1), np.ones(1), np.ones(1), manning_n=0.1, tan_icr=0.2
        )
        effect = WaterUptake(rate=0.1, dry_rate=dry_rate)
        effect.setup(grid, p)
        p.water[:] = 0.5
        p.node[:] = 4
        for _ in range(10):
            effect.update(grid, p, 1.0)
        assert p.water[0] == pytest.approx(expected, rel=1e-12)


def test_water_lengthens_the_runout(runout):
    base, _ = runout()
    # The flat ground is wet; the columns soak it up as they reach it.
    wet_floor = lambda g: np.where(g.x_of_node > 195.0, 0.9, 0.1)  # noqa: E731
    effect = WaterUptake(covariate="wetness", threshold=0.8, rate=0.2, reduction=0.7)
    soaked, _ = runout([effect], wetness=wet_floor)
    assert soaked.particles.water.mean() > 0.5
    assert soaked.particles.x.mean() > base.particles.x.mean() + 5.0
    assert soaked.particles.x.max() > base.particles.x.max() + 5.0


def test_bad_parameters():
    with pytest.raises(ValueError, match="not both"):
        WaterUptake(wet_classes=[4], threshold=0.5)
    with pytest.raises(ValueError, match="reduction"):
        WaterUptake(reduction=1.5)
    with pytest.raises(ValueError, match="rate"):
        WaterUptake(rate=-0.1)
    with pytest.raises(ValueError, match="empty"):
        WaterUptake(wet_classes=[])
    assert WaterUptake(covariate="wetness", threshold=0.8).requires == (
        "covariate__wetness",
    )


def test_classes_of_a_second_covariate_hold_a_share_of_the_softening():
    # hand-computed: a saturated column (w = 1 after a long time at rate 1)
    # softens by reduction x share of its class: 0.6 x 0.25 over class 1,
    # 0.6 x 1 over class 2 (not listed), 0 where dry
    from landlab import RasterModelGrid

    from landlab_dipm.particles import ParticleState

    grid = RasterModelGrid((2, 3), xy_spacing=10.0)
    grid.add_field("covariate__wetness", np.array([0.9, 0.9, 0.1] * 2))
    grid.add_field("covariate__landcover", np.array([1.0, 2.0, 1.0] * 2))
    z = np.zeros(3)
    p = ParticleState.create(z, z, np.ones(3), np.ones(3), manning_n=0.1, tan_icr=0.2)
    effect = WaterUptake(
        covariate="wetness", threshold=0.5, rate=1.0, reduction=0.6,
        hold_covariate="landcover", share_by_class={1: 0.25},
    )  # fmt: skip
    assert effect.requires == ("covariate__wetness", "covariate__landcover")
    effect.setup(grid, p)
    p.node[:] = [0, 1, 2]
    for _ in range(400):
        effect.update(grid, p, 0.1)
    np.testing.assert_allclose(p.water, [1.0, 1.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(
        p.tan_icr, [0.2 * (1 - 0.15), 0.2 * (1 - 0.6), 0.2], rtol=1e-12
    )
    with pytest.raises(ValueError, match="needs hold_covariate"):
        WaterUptake(covariate="wetness", threshold=0.5, share_by_class={1: 0.5})
    with pytest.raises(ValueError, match=r"share_by_class\[1\] must be in"):
        WaterUptake(hold_covariate="landcover", share_by_class={1: 1.5})


def test_a_ramp_wets_the_ground_gradually():
    # hand-computed: threshold 0.5, ramp 0.4: the ground's wetness g is 0 at
    # v <= 0.3, 0.5 at 0.5, 0.75 at 0.6, 1 at v >= 0.7; from dry, a column's
    # water is g (1 - exp(-r t)) exactly, then it keeps it on drier ground
    # (no dry_rate) or dries towards g (with one)
    from landlab import RasterModelGrid

    from landlab_dipm.particles import ParticleState

    grid = RasterModelGrid((2, 5), xy_spacing=10.0)
    grid.add_field("covariate__wetness", np.array([0.2, 0.5, 0.6, 0.9, np.nan] * 2))
    z = np.zeros(5)
    p = ParticleState.create(z, z, np.ones(5), np.ones(5), manning_n=0.1, tan_icr=0.2)
    effect = WaterUptake(
        covariate="wetness", threshold=0.5, ramp=0.4, rate=0.5, reduction=0.8
    )
    effect.setup(grid, p)
    p.node[:] = [0, 1, 2, 3, 4]
    for _ in range(10):
        effect.update(grid, p, 0.2)  # t = 2 s
    g = np.array([0.0, 0.5, 0.75, 1.0, 0.0])
    np.testing.assert_allclose(p.water, g * (1 - math.exp(-1.0)), rtol=1e-12)
    np.testing.assert_allclose(p.tan_icr, 0.2 * (1 - 0.8 * p.water), rtol=1e-12)
    p.node[:] = 1  # onto ground of g = 0.5: the wetter columns keep their water
    before = p.water.copy()
    effect.update(grid, p, 0.2)
    rise = before < 0.5
    np.testing.assert_array_equal(p.water[~rise], before[~rise])
    assert (p.water[rise] > before[rise]).all()
    drying = WaterUptake(
        covariate="wetness", threshold=0.5, ramp=0.4, rate=0.5, dry_rate=0.1
    )
    drying.setup(grid, p)
    p.water[:] = 1.0
    drying.update(grid, p, 2.0)
    np.testing.assert_allclose(p.water, 0.5 + 0.5 * math.exp(-0.2), rtol=1e-12)
    with pytest.raises(ValueError, match="ramp must be >= 0"):
        WaterUptake(covariate="wetness", threshold=0.5, ramp=-1.0)
    with pytest.raises(ValueError, match="a ramp needs a threshold"):
        WaterUptake(ramp=0.2)


def _soaking_on_a_slope(make_plane, skip, steps):
    # Three lonely columns (no pair forces: 25 m apart, far beyond d_lim) at
    # rest on a 10 degree plane, i_cr 15 or 30 degrees: A on wet ground,
    # softened below the slope; B on wet ground, held even when saturated
    # (tan 30 (1 - 0.5) = 0.289 > tan 10); C on dry ground.
    grid = make_plane(shape=(12, 30), dx=10.0, slope_deg=10.0)
    grid.add_field("covariate__wetness", np.where(grid.y_of_node < 60.0, 1.0, 0.0))

    class Model(DepthIntegratedParticleMethod):
        SKIP_RESTING = skip

    dipm = Model(
        grid,
        particles={
            "x": np.array([100.0, 100.0, 100.0]),
            "y": np.array([20.0, 45.0, 90.0]),
            "volume": np.full(3, 5.0),
        },
        critical_angle_deg=15.0,
        spacing=2.0,
        effects=[WaterUptake(covariate="wetness", threshold=0.5, rate=0.5,
                             reduction=0.5)],
        dt_max=0.1,
    )  # fmt: skip
    p = dipm.particles
    p.tan_icr[p.pid == 1] = p.tan_icr_base[p.pid == 1] = math.tan(math.radians(30.0))
    started = None
    starts = []  # the time at the start of each step
    for _ in range(steps):
        starts.append(dipm.time)
        dipm._substep(0.1)
        a = p.pid == 0
        if started is None and (p.vx[a] != 0.0).any():
            started = dipm.time
    return dipm, started, np.array(starts)


def test_resting_columns_softened_by_water_start_as_without_skipping(make_plane):
    # Hand-computed release of A: tan_icr(t) = tan 15 (1 - 0.5 (1 - e^{-0.5 t}))
    # reaches tan 10 at t* = -ln(1 - 2 (1 - tan 10 / tan 15)) / 0.5 = 2.30 s.
    # The skipping of resting columns must not delay it, nor change a bit of
    # the run; B's water reaches 1 to the bit within 37 / r = 74 s (1 - w <
    # 2^-53) and C never changes, so from then on both are skipped.
    steps = 1000
    t_star = (
        -math.log(
            1.0
            - 2.0 * (1.0 - math.tan(math.radians(10.0)) / math.tan(math.radians(15.0)))
        )
        / 0.5
    )
    assert t_star == pytest.approx(2.30, abs=0.01)
    off, started_off, _ = _soaking_on_a_slope(make_plane, False, steps)
    on, started_on, starts = _soaking_on_a_slope(make_plane, True, steps)
    assert started_on == started_off
    assert t_star <= started_on <= t_star + 0.2  # within two steps (<= 0.1 s)
    for name in ("x", "y", "vx", "vy", "water", "tan_icr", "pid"):
        np.testing.assert_array_equal(
            getattr(on.particles, name), getattr(off.particles, name), err_msg=name
        )
    assert off.skipped_column_steps == 0
    # C from its third step on, B from two steps after 74 s on; A moves
    late = int(np.count_nonzero(starts > 74.0))
    assert late > 100
    assert on.skipped_column_steps >= (steps - 3) + (late - 2)
    assert on.skipped_column_steps < 2 * steps
