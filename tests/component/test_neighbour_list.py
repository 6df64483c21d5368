"""The neighbour list with a skin, and the skipping of columns at rest."""

import numpy as np
import pytest

from landlab_dipm import DepthIntegratedParticleMethod
from landlab_dipm.kernels.cell_list import bin_particles, build_cell_list
from landlab_dipm.kernels.neighbours import (
    build_pair_list,
    displacement_blocks,
    list_still_valid,
    relative_displacement,
)


def _run(make_plane, make_patch, skip, steps=500):
    grid = make_plane(shape=(30, 60), dx=10.0, slope_deg=25.0, flat_from=250.0)
    patch = make_patch(120.0, 150.0, 30.0, 5.0, 2.0, round_patch=True)

    class Model(DepthIntegratedParticleMethod):
        SKIP_RESTING = skip

    dipm = Model(grid, particles=patch)
    for _ in range(steps):
        dipm._substep(1.0)
    return dipm


def test_half_list_holds_every_pair_once():
    rng = np.random.default_rng(4)
    x = rng.uniform(0, 60, 500)
    y = rng.uniform(0, 40, 500)
    radius = 6.0
    for sort in (False, True):
        ncx, ncy = int(60 // 3.0) + 1, int(40 // 3.0) + 1
        cell_of = bin_particles(x, y, np.ones(500, bool), origin=(0.0, 0.0),
                                cell_size=(3.0, 3.0), shape=(ncy, ncx))  # fmt: skip
        start, order = build_cell_list(cell_of, ncx * ncy)
        xs, ys, cells = x, y, (cell_of, start, order, ncx, ncy, 2, 2)
        if sort:
            xs, ys = x[order], y[order]
            cells = (cell_of[order], start, None, ncx, ncy, 2, 2)
        pl = build_pair_list(xs, ys, cells=cells, radius=radius, chunk_size=64)
        got = {
            (i, int(j))
            for i in range(500)
            for j in pl.nbr[pl.start[i] : pl.start[i + 1]]
        }
        d = np.hypot(xs[:, None] - xs[None, :], ys[:, None] - ys[None, :])
        ii, jj = np.nonzero(d < radius)
        want = {(int(i), int(j)) for i, j in zip(ii, jj, strict=True) if i < j}
        assert got == want
        assert len(pl.bounds) - 1 == (8 if sort else 1)


def test_drift_does_not_count_as_displacement():
    x = np.arange(5.0)
    y = np.zeros(5)
    on = np.ones(5, bool)
    assert relative_displacement(x + 7.0, y - 3.0, x, y, on) == 0.0
    moved = relative_displacement(x + [0, 0, 1.0, 0, 0], y, x, y, on)
    assert moved == 0.5  # half the spread: no pair closed in by more than 1


def test_list_is_reused_and_resting_columns_skipped_alike(make_plane, make_patch):
    a = _run(make_plane, make_patch, skip=False)
    b = _run(make_plane, make_patch, skip=True)
    assert a.n_steps == b.n_steps == 500
    assert a.neighbour_rebuilds < 0.5 * a.n_steps  # the list outlives steps
    assert a.skipped_column_steps == 0
    assert b.skipped_column_steps > 50 * b.particles.size  # deposited early
    for name in ("x", "y", "vx", "vy", "h", "pid", "active"):
        np.testing.assert_allclose(
            getattr(a.particles, name), getattr(b.particles, name), rtol=0,
            atol=1e-9, err_msg=name,
        )  # fmt: skip
    # the grid passes took the deposit's squares from the held layer, and
    # gave the fields the plain scatter gives, the grid holding the volume
    assert a.held_columns == 0
    assert b.held_columns > 0.5 * b.particles.size
    for field in (
        "landslide__flow_depth",
        "landslide__deposit_thickness",
        "landslide__max_flow_depth",
        "landslide__affected",
    ):
        np.testing.assert_allclose(
            a.grid.at_node[field], b.grid.at_node[field], rtol=0, atol=1e-9
        )
    on_grid = b.grid.at_node["landslide__flow_depth"].sum() * b.grid.dx**2
    assert on_grid == pytest.approx(b.particles.total_volume(), rel=1e-12)


def test_block_test_never_keeps_a_list_that_misses_a_pair():
    """Brute force over random moves: whenever ``list_still_valid`` keeps a
    list, every pair now closer than ``d_lim`` is in it; and two masses
    sliding apart, each as a whole, keep theirs."""
    rng = np.random.default_rng(11)
    d_lim, skin = 4.0, 1.0
    radius = d_lim + skin
    kept = missed = 0
    for _ in range(60):
        n = 300
        x = rng.uniform(0, 60, n)
        left = x < 30
        x[~left] += 20.0  # two masses 20 m apart
        y = rng.uniform(0, 40, n)
        on = np.ones(n, bool)
        # with drifts of their own, and a jitter of each column
        scale = rng.choice([0.02, 0.1, 0.3])
        dx = np.where(left, -1.5, 1.5) * rng.uniform(0, 1) + rng.normal(0, scale, n)
        dy = rng.normal(0, scale, n)
        blocks = displacement_blocks(x, y, on, radius=radius, max_blocks=10_000)
        if not list_still_valid(x + dx, y + dy, x, y, blocks=blocks, skin=skin,
                                d_lim=d_lim):  # fmt: skip
            continue
        kept += 1
        listed = np.hypot(x[:, None] - x[None, :], y[:, None] - y[None, :]) < radius
        xn, yn = x + dx, y + dy
        close = np.hypot(xn[:, None] - xn[None, :], yn[:, None] - yn[None, :]) < d_lim
        missed += int(np.count_nonzero(close & ~listed))
    assert missed == 0
    assert 10 < kept < 60  # some lists kept (and checked), some not


def test_masses_sliding_apart_keep_their_list():
    x = np.concatenate([np.arange(0.0, 20.0, 2.0), np.arange(60.0, 80.0, 2.0)])
    y = np.zeros(x.size)
    on = np.ones(x.size, bool)
    move = np.where(x < 40, -2.5, 2.5)  # 5 m apart from each other, rigidly
    blocks = displacement_blocks(x, y, on, radius=5.0, max_blocks=1000)
    assert list_still_valid(x + move, y, x, y, blocks=blocks, skin=1.0, d_lim=4.0)
    assert relative_displacement(x + move, y, x, y, on) > 0.5  # the global test


def test_neighbouring_blocks_closing_in_make_the_list_stale():
    """Two columns 5.1 m apart (not listed at radius 5) in neighbouring
    blocks, each block moving rigidly towards the other by 0.6 m: now 3.9 m
    apart, inside d_lim = 4, so the list must go."""
    x = np.array([0.0, 5.1])
    y = np.zeros(2)
    on = np.ones(2, bool)
    blocks = displacement_blocks(x, y, on, radius=5.0, max_blocks=100)
    assert blocks.block.tolist() == [0, 1]
    moved = x + [0.6, -0.6]
    assert not list_still_valid(moved, y, x, y, blocks=blocks, skin=1.0, d_lim=4.0)


def _deposit_and_flow(make_plane, make_patch, skip, hold_after):
    # A thin patch on the flat, at rest within a few steps, and a thick one
    # up the 25 degree slope that runs down into it later.
    grid = make_plane(shape=(30, 60), dx=10.0, slope_deg=25.0, flat_from=250.0)
    low = make_patch(330.0, 150.0, 30.0, 5.0, 1.0)
    high = make_patch(150.0, 150.0, 30.0, 5.0, 4.0, round_patch=True)
    both = {k: np.concatenate([low[k], high[k]]) for k in low}

    class Model(DepthIntegratedParticleMethod):
        SKIP_RESTING = skip
        HOLD_AFTER = hold_after

    return Model(grid, particles=both)


def _deposit_then_flow(make_plane, make_patch, skip, hold_after):
    dipm = _deposit_and_flow(make_plane, make_patch, skip, hold_after)
    for _ in range(600):
        dipm._substep(1.0)
    return dipm


def test_a_held_deposit_woken_by_a_later_flow(make_plane, make_patch):
    plain = _deposit_then_flow(make_plane, make_patch, skip=False, hold_after=10)
    kept = _deposit_then_flow(make_plane, make_patch, skip=True, hold_after=10**9)
    held = _deposit_then_flow(make_plane, make_patch, skip=True, hold_after=10)
    assert plain.held_columns == kept.held_columns == 0
    assert held.released_held_columns > 0  # the flow woke the deposit
    assert held.held_columns > 0
    # a woken column's sums add the pairs found back after its listed ones
    # (docs/theory.md, "Neighbour search"): equal but for the last bits
    for name in ("x", "y", "vx", "vy", "h"):
        np.testing.assert_allclose(
            getattr(held.particles, name), getattr(kept.particles, name),
            rtol=1e-12, atol=1e-12, err_msg=name,
        )  # fmt: skip
    for field in (
        "landslide__flow_depth",
        "landslide__deposit_thickness",
        "landslide__max_flow_depth",
        "landslide__max_speed",
        "landslide__affected",
    ):
        for other in (plain, kept):
            np.testing.assert_allclose(
                held.grid.at_node[field], other.grid.at_node[field], rtol=0,
                atol=1e-9, err_msg=field,
            )  # fmt: skip
    fa, fb = held.footprints(), kept.footprints()
    assert fa.keys() == fb.keys()
    for source in fa:
        np.testing.assert_array_equal(fa[source], fb[source])
    on_grid = held.grid.at_node["landslide__flow_depth"].sum() * 100.0
    assert on_grid == pytest.approx(held.particles.total_volume(), rel=1e-12)


def test_woken_held_columns_feel_their_held_neighbours_at_every_step(
    make_plane, make_patch
):
    # The list built while the deposit is held leaves out the pairs of two
    # held columns; a column woken gets its pairs back before it moves.
    # Stepped side by side with a run that never holds, the heights and
    # interaction accelerations agree at every step, not only at the end.
    held = _deposit_and_flow(make_plane, make_patch, True, 10)
    kept = _deposit_and_flow(make_plane, make_patch, True, 10**9)
    worst = 0.0
    for _ in range(600):
        held._substep(1.0)
        kept._substep(1.0)
        awake = ~held._frozen
        for a, b in ((held.particles.h, kept.particles.h), (held._ax, kept._ax)):
            worst = max(worst, float(np.max(np.abs(a - b)[awake], initial=0.0)))
    assert held.released_held_columns > 0
    assert worst < 1e-9
