"""The held layer: squares of still columns summed once, in fixed point."""

import numpy as np
import pytest

from landlab_dipm.kernels.grid_fields import (
    HELD_QUANTUM,
    held_layer,
    hold_footprints,
    scatter_footprints,
)

GEOM = (0.0, 0.0, 10.0, 6, 9)  # 6 rows x 9 columns of 10 m cells


def _columns(seed, n=400):
    rng = np.random.default_rng(seed)
    x = rng.uniform(-5.0, 95.0, n)  # some beyond the outermost nodes
    y = rng.uniform(-5.0, 55.0, n)
    v = rng.uniform(1.0, 300.0, n)
    h = rng.uniform(0.05, 4.0, n)
    still = np.zeros(n)
    return x, y, v, h, still


def _hold(layer, n_held, cols, take, release=False):
    x, y, v, h, still = cols
    return hold_footprints(
        x, y, v, h, take, grid_geometry=GEOM, layer=layer, n_held=n_held,
        vx=still, vy=still, rest_speed=0.01, release=release,
    )  # fmt: skip


def test_released_columns_leave_no_trace():
    # Hold every column, release them in another order in three batches:
    # the sums return to zero exactly, and no node stays listed.
    cols = _columns(1)
    n = cols[0].size
    layer = held_layer(54)
    count = _hold(layer, 0, cols, np.ones(n, bool))
    assert count == np.count_nonzero(layer.count)
    order = np.random.default_rng(2).permutation(n)
    for part in np.array_split(order, 3):
        take = np.zeros(n, bool)
        take[part] = True
        count = _hold(layer, count, cols, take, release=True)
        listed = np.sort(layer.written[:count])
        np.testing.assert_array_equal(listed, np.flatnonzero(layer.count))
    assert count == 0
    for a in layer[:5]:
        assert not a.any()


def test_sums_do_not_depend_on_the_order_columns_are_held():
    cols = _columns(3)
    n = cols[0].size
    a, b = held_layer(54), held_layer(54)
    _hold(a, 0, cols, np.ones(n, bool))
    half = np.arange(n) % 2 == 0
    m = _hold(b, 0, cols, ~half)
    _hold(b, m, cols, half)
    for name in ("depth", "deposit", "cover", "covered", "count"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))


@pytest.mark.parametrize("seed", [4, 5])
def test_scatter_from_a_held_layer_equals_spreading_every_column(seed):
    # Half the columns held (at rest), the other half moving and spread on
    # top: every output within a quantum per square of the plain scatter,
    # the same nodes written, the grid holding exactly the volume.
    x, y, v, h, _ = cols = _columns(seed)
    n = x.size
    rng = np.random.default_rng(seed + 10)
    held = rng.random(n) < 0.5
    vx = np.where(held, 0.0, rng.uniform(0.0, 2.0, n))
    vy = np.zeros(n)
    active = held | (rng.random(n) < 0.9)
    layer = held_layer(54)
    n_held = _hold(layer, 0, cols, held)

    def scatter(**kw):
        out = {k: np.zeros(54) for k in ("depth", "deposit", "cover", "covered")}
        written = np.zeros(54, np.int64)
        count = scatter_footprints(
            x, y, v, h, active, grid_geometry=GEOM, vx=vx, vy=vy, rest_speed=0.01,
            min_cover=0.5, written=written, n_written=None, **out, **kw,
        )  # fmt: skip
        return out, np.sort(written[:count])

    plain, nodes = scatter()
    got, got_nodes = scatter(held=held, layer=layer, n_held=n_held)
    np.testing.assert_array_equal(got_nodes, nodes)
    squares = float(layer.count.max())
    tol = squares * HELD_QUANTUM
    for k in ("depth", "deposit", "cover"):
        np.testing.assert_allclose(got[k], plain[k], rtol=0, atol=tol, err_msg=k)
    # the depth over the part covered: a ratio, within the same relative error
    np.testing.assert_allclose(got["covered"], plain["covered"], rtol=1e-9)
    assert got["depth"].sum() * 100.0 == pytest.approx(v[active].sum(), rel=1e-12)


def test_a_held_layer_needs_the_cover():
    x, y, v, h, still = _columns(6, n=3)
    with pytest.raises(ValueError, match="needs cover"):
        scatter_footprints(
            x, y, v, h, np.ones(3, bool), grid_geometry=GEOM, depth=np.zeros(54),
            held=np.zeros(3, bool), layer=held_layer(54),
        )  # fmt: skip
