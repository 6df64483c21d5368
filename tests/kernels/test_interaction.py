"""Pair interaction kernel (eq. 3) and the paper's Fig. 2 (eq. 2)."""

import math

import numpy as np
import pytest

from landlab_dipm.kernels.cell_list import bin_particles, build_cell_list
from landlab_dipm.kernels.interaction import hex_kernel_sum, pair_interaction
from landlab_dipm.verification import eq2_interaction, face_interaction

#: Stated tolerance of the Fig. 2 comparison on 0.8 <= d/d0 <= 1.2: the pair
#: model with alpha = 0.6 gives 0.78 (at d/d0 = 1.155, where the second
#: neighbour shell leaves d_lim) to 0.99 of eq. 2; on average 0.88.
FIG2_TOLERANCE = 0.25
FIG2_MEAN_TOLERANCE = 0.15


def _cells(x, y, d_lim):
    ncx = int((x.max() - x.min()) // d_lim) + 1
    ncy = int((y.max() - y.min()) // d_lim) + 1
    cell_of = bin_particles(
        x,
        y,
        np.ones(x.size, bool),
        origin=(x.min(), y.min()),
        cell_size=d_lim,
        shape=(ncy, ncx),
    )
    start, order = build_cell_list(cell_of, ncx * ncy)
    return cell_of, start, order, ncx, ncy


def test_pair_force_matches_eq3():
    d0, d_lim, k0, alpha, g, h0 = 2.0, 4.0, 0.8, 0.6, 9.81, 1.5
    for d in (0.5, 1.0, 2.0, 3.0, 3.99):
        x = np.array([0.0, d])
        y = np.zeros(2)
        ax, ay, _ = pair_interaction(
            x,
            y,
            np.ones(2),
            np.full(2, h0),
            cells=_cells(x, y, d_lim),
            d0=d0,
            d_lim=d_lim,
            k0=k0,
            alpha=alpha,
            gravity=g,
            kappa=1.0,
        )
        f = alpha / 3 * k0 * h0 / d0 * (d_lim - d) / d0
        assert ax[1] == pytest.approx(g * f, rel=1e-12)
        assert ax[0] == pytest.approx(-g * f, rel=1e-12)
        assert ay.tolist() == [0.0, 0.0]
    x = np.array([0.0, 4.0001])
    y = np.zeros(2)
    ax, _, _ = pair_interaction(
        x,
        y,
        np.ones(2),
        np.ones(2),
        cells=_cells(x, y, 4.0),
        d0=d0,
        d_lim=4.0,
        k0=1,
        alpha=0.6,
        gravity=g,
        kappa=1,
    )
    assert ax.tolist() == [0.0, 0.0]  # no force beyond d_lim


def test_thin_column_next_to_a_thick_one_is_pushed_at_most_twice_eq3():
    # Weight of an unequal pair: the harmonic mean 2 V_i V_j / (V_i + V_j).
    # For V_i = 1, V_j = 999 the thin column's acceleration is
    # g f 2 * 999 / 1000 = 1.998 g f (eq. 3's f with the pair mean h0), the
    # thick one's 1.998 g f / 999: equal and opposite forces.
    d0, d_lim, g = 2.0, 4.0, 9.81
    x = np.array([0.0, 1.0])
    y = np.zeros(2)
    h0 = np.array([0.5, 1.5])
    ax, _, _ = pair_interaction(
        x, y, np.array([999.0, 1.0]), h0, cells=_cells(x, y, d_lim), d0=d0,
        d_lim=d_lim, k0=0.5, alpha=0.6, gravity=g, kappa=1.0,
    )  # fmt: skip
    f = 0.6 / 3 * 0.5 * 1.0 / d0 * (d_lim - 1.0) / d0
    assert ax[1] == pytest.approx(g * f * 1.998, rel=1e-12)
    assert ax[0] == pytest.approx(-g * f * 1.998 / 999.0, rel=1e-12)


def test_pair_forces_sum_to_zero():
    rng = np.random.default_rng(1)
    n = 3000
    x = rng.uniform(0, 200, n)
    y = rng.uniform(0, 100, n)
    vol = rng.uniform(5, 50, n)
    h0 = rng.uniform(0.5, 3, n)
    ax, ay, _ = pair_interaction(
        x,
        y,
        vol,
        h0,
        cells=_cells(x, y, 10.0),
        d0=5.0,
        d_lim=10.0,
        k0=1.0,
        alpha=0.6,
        gravity=9.81,
        kappa=1.0,
    )
    scale = np.sum(vol * np.hypot(ax, ay))
    assert abs(np.sum(vol * ax)) < 1e-12 * scale
    assert abs(np.sum(vol * ay)) < 1e-12 * scale


def test_all_pairs_within_range_found():
    """The cell list finds exactly the pairs a brute-force search finds."""
    rng = np.random.default_rng(2)
    x = rng.uniform(0, 50, 400)
    y = rng.uniform(0, 30, 400)
    ax, ay, h = pair_interaction(
        x,
        y,
        np.ones(400),
        np.ones(400),
        cells=_cells(x, y, 4.0),
        d0=2.0,
        d_lim=4.0,
        k0=1.0,
        alpha=0.6,
        gravity=1.0,
        kappa=1.0,
    )
    dx = x[:, None] - x[None, :]
    dy = y[:, None] - y[None, :]
    r = np.hypot(dx, dy)
    with np.errstate(invalid="ignore", divide="ignore"):
        s = np.where((r < 4.0) & (r > 0), 0.2 * 1.0 / 4.0 * (4.0 - r) / r, 0.0)
    np.testing.assert_allclose(ax, (s * dx).sum(1), atol=1e-12)
    np.testing.assert_allclose(ay, (s * dy).sum(1), atol=1e-12)


def test_lattice_kernel_sum_close_to_one():
    assert hex_kernel_sum(1.0, 2.0) == pytest.approx(1.0, abs=0.05)


@pytest.mark.parametrize("orientation", ["x", "y"])
@pytest.mark.parametrize("d_ratio", np.linspace(0.8, 1.2, 9))
def test_fig2_total_interaction_against_eq2(d_ratio, orientation):
    pair = face_interaction(d_ratio, orientation=orientation)
    theory = float(eq2_interaction(d_ratio))
    assert pair == pytest.approx(theory, rel=FIG2_TOLERANCE)


def test_fig2_mean_deviation():
    d = np.linspace(0.8, 1.2, 41)
    ratio = [face_interaction(r) / float(eq2_interaction(r)) for r in d]
    assert abs(np.mean(ratio) - 1.0) < FIG2_MEAN_TOLERANCE


def test_fig2_is_monotonic_like_eq2():
    d = np.linspace(0.8, 1.2, 9)
    pair = [face_interaction(r) for r in d]
    assert all(a > b for a, b in zip(pair, pair[1:], strict=False))
    assert math.isclose(
        face_interaction(1.0, alpha=1.2), 2 * face_interaction(1.0), rel_tol=1e-12
    )  # linear in alpha
