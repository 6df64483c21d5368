"""covered_depth: the depth of the flow over the part of each cell it covers.

Truths written from the geometry, not from the kernel: columns on a square
lattice of spacing ``s`` with ``V = h s**2`` stand on squares of side ``s``
that tile the lattice's extent exactly, so the covered fraction of a cell is
the length of its overlap with that extent over ``dx`` (in each direction),
and a cell counts (cover >= 1/2) exactly when its centre lies inside: the
rule by which a mapped outline is rasterised.
"""

import math

import numpy as np
import pytest

from landlab_dipm.kernels.grid_fields import covered_depth


def _sheet(x_lo, x_hi, y_lo, y_hi, s, h):
    xs = np.arange(x_lo + s / 2, x_hi, s)
    ys = np.arange(y_lo + s / 2, y_hi, s)
    x, y = (a.ravel() for a in np.meshgrid(xs, ys))
    return x, y, np.full(x.size, h * s * s), np.full(x.size, h)


def _run(x, y, v, h, geom, min_cover=0.5):
    n = geom[3] * geom[4]
    cover, depth = np.zeros(n), np.zeros(n)
    covered_depth(x, y, v, h, np.ones(x.size, bool), grid_geometry=geom,
                  cover=cover, out=depth, min_cover=min_cover)  # fmt: skip
    return cover.reshape(geom[3], geom[4]), depth.reshape(geom[3], geom[4])


@pytest.mark.parametrize("s", [2.5, 10 / 3, 5.0, 1.25])
def test_a_uniform_sheet_reads_its_height_at_any_spacing(s):
    # cells of 10 m, sheet over [0, 100] x [0, 100]: every cell fully covered
    geom = (5.0, 5.0, 10.0, 10, 10)
    cover, depth = _run(*_sheet(0.0, 100.0, 0.0, 100.0, s, 1.7), geom)
    assert cover == pytest.approx(np.ones((10, 10)), abs=1e-9)
    assert depth == pytest.approx(np.full((10, 10), 1.7), rel=1e-9)


@pytest.mark.parametrize("edge", [42.0, 44.9, 45.1, 48.0, 51.0])
def test_a_straight_edge_counts_the_cells_whose_centre_is_inside(edge):
    # sheet over x in [0, edge]; node columns at x = 5, 15, ..., 95. The cell
    # of centre xc is covered by (edge - (xc - 5)) / 10, clipped to [0, 1]:
    # at least 1/2 exactly when xc <= edge.
    s = 0.1
    geom = (5.0, 5.0, 10.0, 3, 10)
    cover, depth = _run(*_sheet(0.0, edge, 0.0, 30.0, s, 2.0), geom)
    xc = 5.0 + 10.0 * np.arange(10)
    expected_cover = np.clip((edge - (xc - 5.0)) / 10.0, 0.0, 1.0)
    assert cover[1] == pytest.approx(expected_cover, abs=1e-9)
    counted = depth[1] > 0
    assert counted.tolist() == (xc <= edge + 1e-9).tolist()
    assert depth[1][counted] == pytest.approx(2.0, rel=1e-9)


def test_a_deep_column_over_a_small_part_of_a_cell_is_not_counted():
    # a 5 m deep column of 4 m2 (2 m x 2 m) inside a 10 m cell covers 4 %:
    # the cell's volume average would be 0.2 m, its covered depth reads 0
    geom = (5.0, 5.0, 10.0, 3, 3)
    cover, depth = _run(
        np.array([15.0]), np.array([15.0]), np.array([20.0]), np.array([5.0]), geom
    )
    assert cover[1, 1] == pytest.approx(0.04)
    assert depth.max() == 0.0
    # with no minimum cover it reads the column's own height, not 0.2 m
    _, depth = _run(
        np.array([15.0]),
        np.array([15.0]),
        np.array([20.0]),
        np.array([5.0]),
        geom,
        min_cover=0.0,
    )
    assert depth[1, 1] == pytest.approx(5.0)


def test_overlapping_columns_read_their_mean_height_over_the_cover():
    # two columns of 1 m and 3 m, each 10 m x 10 m, both centred on one
    # node: cover 2 (overlaps summed), depth (1 + 3) / 2 = 2 m, the mean
    geom = (5.0, 5.0, 10.0, 3, 3)
    cover, depth = _run(
        np.array([15.0, 15.0]), np.array([15.0, 15.0]),
        np.array([100.0, 300.0]), np.array([1.0, 3.0]), geom,
    )  # fmt: skip
    assert cover[1, 1] == pytest.approx(2.0)
    assert depth[1, 1] == pytest.approx(2.0)
    assert math.isclose(depth.sum(), 2.0)
