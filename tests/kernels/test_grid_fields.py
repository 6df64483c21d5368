import numpy as np
import pytest

from landlab_dipm.kernels.grid_fields import (
    count_status,
    mark_footprints,
    scatter_footprints,
    scatter_volume,
)
from landlab_dipm.seeding import column_area, hex_lattice


def test_scatter_conserves_volume_anywhere_on_the_grid():
    rng = np.random.default_rng(4)
    x = rng.uniform(0, 90, 5000)
    y = rng.uniform(0, 40, 5000)
    v = rng.uniform(1, 10, 5000)
    depth = scatter_volume(
        x, y, v, np.ones(5000, bool), grid_geometry=(0.0, 0.0, 10.0, 5, 10)
    )
    assert depth.sum() * 100.0 == pytest.approx(v.sum(), rel=1e-12)
    assert depth.min() >= 0


def test_scatter_skips_inactive():
    d = scatter_volume(
        np.array([5.0]),
        np.array([5.0]),
        np.array([100.0]),
        np.array([False]),
        grid_geometry=(0.0, 0.0, 10.0, 2, 2),
    )
    assert d.sum() == 0.0


def test_footprints_dedupe_consecutive_visits():
    last = np.full(10, -1, np.int64)
    codes = np.zeros(50, np.int64)
    n = 0
    for _ in range(5):
        n = mark_footprints(
            np.array([3, 4]),
            np.array([1, 2]),
            np.ones(2, bool),
            last_source=last,
            codes=codes,
            count=n,
        )
    assert sorted(codes[:n].tolist()) == [13, 24]


def test_footprints_conserve_volume_anywhere_on_the_grid():
    # Columns anywhere, edges and corners included, of any size up to a few
    # cells: the grid holds exactly their volume.
    rng = np.random.default_rng(5)
    n = 3000
    x = rng.uniform(0, 90, n)
    y = rng.uniform(0, 40, n)
    v = rng.uniform(1, 400, n)
    h = rng.uniform(0.05, 5.0, n)
    active = rng.random(n) > 0.1
    depth = np.zeros(50)
    scatter_footprints(
        x, y, v, h, active, grid_geometry=(0.0, 0.0, 10.0, 5, 10), depth=depth
    )
    assert depth.sum() * 100.0 == pytest.approx(v[active].sum(), rel=1e-12)
    assert depth.min() >= 0


def test_footprint_covering_half_a_cell_reads_half_the_height():
    # A 2 m column of 100 m2 (a 10 m square) centred on a cell edge between
    # two 10 m cells: each cell is half covered, so each reads 1 m.
    depth = np.zeros(9)
    scatter_footprints(
        np.array([15.0]), np.array([10.0]), np.array([200.0]), np.array([2.0]),
        np.ones(1, bool), grid_geometry=(0.0, 0.0, 10.0, 3, 3), depth=depth,
    )  # fmt: skip
    expected = np.zeros((3, 3))
    expected[1, 1] = expected[1, 2] = 1.0
    np.testing.assert_allclose(depth.reshape(3, 3), expected, atol=1e-12)


@pytest.mark.parametrize("cells_per_spacing", [2, 3, 4])
def test_uniform_layer_reads_its_height_at_any_spacing(cells_per_spacing):
    # A hexagonal lattice of columns of height h0 (volume h0 * sqrt(3)/2 d0^2,
    # the area each stands for) over a 200 m square: the cells inside read
    # h0 whatever d0, so the depth field is a property of the flow, not of
    # the particle count. The squares do not tile a hexagonal lattice
    # exactly; over a 10 m cell holding 8 to 32 columns the error stays
    # within a few per cent.
    dx, h0 = 10.0, 1.5
    d0 = dx / cells_per_spacing
    x, y = hex_lattice(100.0 + d0 / 4, 100.0 + d0 / 4, 300.0, 300.0, d0)
    vol = np.full(x.size, h0 * column_area(d0))
    depth = np.zeros(40 * 40)
    scatter_footprints(
        x, y, vol, np.full(x.size, h0), np.ones(x.size, bool),
        grid_geometry=(0.0, 0.0, dx, 40, 40), depth=depth,
    )  # fmt: skip
    d = depth.reshape(40, 40)
    inside = d[12:29, 12:29]  # cells whose footprint lies inside the square
    assert inside.mean() == pytest.approx(h0, rel=0.01)
    assert np.abs(inside - h0).max() < 0.08 * h0
    assert d[:8].max() == 0.0 and d[33:].max() == 0.0  # nothing far outside


def test_deposit_is_the_depth_of_columns_at_rest():
    rng = np.random.default_rng(6)
    n = 2000
    x = rng.uniform(0, 90, n)
    y = rng.uniform(0, 40, n)
    vx = rng.choice([0.0, 0.001, 2.0], n)
    vy = np.zeros(n)
    v = rng.uniform(1, 10, n)
    h = rng.uniform(0.1, 2.0, n)
    active = rng.random(n) > 0.1
    geom = (0.0, 0.0, 10.0, 5, 10)
    depth, deposit = np.zeros(50), np.zeros(50)
    scatter_footprints(
        x, y, v, h, active, grid_geometry=geom, depth=depth, deposit=deposit,
        vx=vx, vy=vy, rest_speed=0.01,
    )  # fmt: skip
    resting = active & (np.abs(vx) < 0.01)
    alone, rest_alone = np.zeros(50), np.zeros(50)
    scatter_footprints(x, y, v, h, active, grid_geometry=geom, depth=alone)
    scatter_footprints(x, y, v, h, resting, grid_geometry=geom, depth=rest_alone)
    np.testing.assert_allclose(depth, alone, rtol=1e-12)
    np.testing.assert_allclose(deposit, rest_alone, rtol=1e-12, atol=1e-15)
    assert deposit.sum() * 100 == pytest.approx(v[resting].sum(), rel=1e-12)


def test_count_status_counts_number_and_volume():
    v = np.array([1.0, 2.0, 4.0, 8.0])
    status = np.array([0, 1, 3, 1])
    assert count_status(status, v, 1) == (2, 10.0)
    assert count_status(status, v, 3) == (1, 4.0)
