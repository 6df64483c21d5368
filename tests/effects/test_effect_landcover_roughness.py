"""LandcoverRoughness: n per land-cover class."""

import numpy as np
import pytest
from landlab import RasterModelGrid

from landlab_dipm.effects import LandcoverRoughness
from landlab_dipm.particles import ParticleState


def _state(n_particles, n=0.1):
    z = np.zeros(n_particles)
    return ParticleState.create(
        z, z, np.ones(n_particles), np.ones(n_particles), manning_n=n, tan_icr=0.1
    )


def _stripes():
    grid = RasterModelGrid((4, 5), xy_spacing=10.0)
    classes = np.array([1.0, 2.0, 3.0, 4.0, np.nan])
    grid.add_field("covariate__landcover", np.tile(classes, 4), at="node")
    return grid


def test_factor_on_listed_classes_exactly():
    grid = _stripes()
    p = _state(6)
    p.manning_n[:] = [0.1, 0.1, 0.1, 0.1, 0.1, 0.07]
    effect = LandcoverRoughness(classes=[1, 3], factor=2.5)
    effect.setup(grid, p)
    p.node[:] = [0, 1, 2, 3, 4, 7]  # classes 1, 2, 3, 4, NaN, 3
    effect.update(grid, p, 0.5)
    assert p.manning_n.tolist() == [0.25, 0.1, 0.25, 0.1, 0.1, 0.07 * 2.5]
    np.testing.assert_array_equal(p.n_base, [0.1] * 5 + [0.07])
    # Back over grass, the baseline n returns exactly.
    p.node[:] = 1
    effect.update(grid, p, 0.5)
    np.testing.assert_array_equal(p.manning_n, p.n_base)


def test_absolute_n_by_class_wins_over_factor():
    grid = _stripes()
    p = _state(5)
    effect = LandcoverRoughness(factor=2.0, n_by_class={"2": 0.3, 4: 0.02})
    assert effect.params["n_by_class"] == {2: 0.3, 4: 0.02}
    effect.setup(grid, p)
    p.node[:] = [0, 1, 2, 3, -1]
    effect.update(grid, p, 0.1)
    assert p.manning_n.tolist() == [0.2, 0.3, 0.1, 0.02, 0.1]


def test_a_factor_for_every_class():
    # hand-computed: n_base 0.1 (0.08 for the last column) times each class's
    # own factor; factor_by_class overrides the scalar factor on its classes,
    # n_by_class overrides both; NaN and off-grid keep n_base
    grid = _stripes()
    p = _state(6)
    p.manning_n[:] = [0.1, 0.1, 0.1, 0.1, 0.1, 0.08]
    effect = LandcoverRoughness(
        classes=[1, 2], factor=3.0, factor_by_class={1: 2.5, 3: 0.4},
        n_by_class={4: 0.02},
    )  # fmt: skip
    effect.setup(grid, p)
    p.node[:] = [0, 1, 2, 3, 4, 7]  # classes 1, 2, 3, 4, NaN, 3
    effect.update(grid, p, 0.5)
    np.testing.assert_allclose(
        p.manning_n, [0.25, 0.3, 0.04, 0.02, 0.1, 0.032], rtol=1e-15
    )
    with pytest.raises(ValueError, match=r"factor_by_class\[2\] must be > 0"):
        LandcoverRoughness(factor_by_class={2: -1.0})
    with pytest.raises(ValueError, match="factor_by_class must map"):
        LandcoverRoughness(factor_by_class=2.0)


def test_component_sees_the_class_n(runout):
    lc = lambda g: np.where(g.y_of_node < 95.0, 1.0, 2.0)  # noqa: E731
    dipm, grid = runout([LandcoverRoughness(factor=2.0)], landcover=lc)
    p = dipm.particles
    forest = grid.at_node["covariate__landcover"][p.node] == 1.0
    assert forest.any() and (~forest).any()
    np.testing.assert_array_equal(p.manning_n[forest], 0.2)
    np.testing.assert_array_equal(p.manning_n[~forest], 0.1)


def test_rougher_forest_shortens_the_runout(runout):
    base, _ = runout()
    rough, _ = runout([LandcoverRoughness(factor=2.0)], landcover=1.0)
    smooth, _ = runout([LandcoverRoughness(factor=0.5)], landcover=1.0)
    reach = [d.particles.x.mean() for d in (smooth, base, rough)]
    assert reach[0] > reach[1] + 1.0 > reach[2] + 2.0
    assert rough.particles.x.max() < base.particles.x.max()


def test_bad_parameters():
    with pytest.raises(ValueError, match="factor"):
        LandcoverRoughness(factor=-1.0)
    with pytest.raises(ValueError, match="n_by_class"):
        LandcoverRoughness(n_by_class={1: 0.0})
    with pytest.raises(ValueError, match="integers"):
        LandcoverRoughness(classes=[1.5])
    with pytest.raises(ValueError, match="unknown parameter"):
        LandcoverRoughness(n=0.2)
    with pytest.raises(ValueError, match="covariate__landcover"):
        LandcoverRoughness().check(RasterModelGrid((3, 3)))
