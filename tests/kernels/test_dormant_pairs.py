"""A list that leaves out the pairs of held columns, and the pairs found back.

The truth is a brute-force distance matrix, not the list builder: the list
built with ``skip`` must hold every pair within the radius but those of two
skipped columns, and :func:`dormant_pairs` must give back exactly the
left-out pairs of the columns woken, each once, whatever the order they are
woken in. The interaction and the rest test on the pruned list plus those
pairs must then read what they read on the full list.
"""

import numpy as np
import pytest

from landlab_dipm.kernels.cell_list import bin_particles, build_cell_list
from landlab_dipm.kernels.interaction import pair_interaction
from landlab_dipm.kernels.neighbours import (
    build_pair_list,
    dormant_pairs,
    resting_columns,
)

RADIUS = 2.5
D_LIM = 2.0


def _columns(seed, n=500, held_share=0.6):
    """Columns in cell order (the fast path), a share of them held."""
    rng = np.random.default_rng(seed)
    x = rng.uniform(0.0, 40.0, n)
    y = rng.uniform(0.0, 25.0, n)
    on = np.ones(n, bool)
    kx, ky = 4, 2
    ncx = int(40.0 // (RADIUS / kx)) + 1
    ncy = int(25.0 // (RADIUS / ky)) + 1
    cell_of = bin_particles(
        x, y, on, origin=(0.0, 0.0), cell_size=(RADIUS / kx, RADIUS / ky),
        shape=(ncy, ncx),
    )  # fmt: skip
    start, order = build_cell_list(cell_of, ncx * ncy)
    x, y, cell_of = x[order], y[order], cell_of[order]
    held = rng.uniform(size=n) < held_share
    cells = (cell_of, start, None, ncx, ncy, kx, ky)
    return x, y, held, cells, rng


def _pairs_of(pl):
    i = np.repeat(np.arange(pl.start.size - 1), np.diff(pl.start))
    return {(int(a), int(b)) for a, b in zip(i, pl.nbr[: pl.start[-1]], strict=True)}


def _brute(x, y):
    d = np.hypot(x[:, None] - x[None, :], y[:, None] - y[None, :])
    a, b = np.nonzero(np.triu(d < RADIUS, k=1))
    return {(int(i), int(j)) for i, j in zip(a, b, strict=True)}


def _wake(x, y, held, cells, batches):
    none = np.zeros(0, np.int64)
    extra, n_pairs = (none, none), 0
    listed = np.zeros(x.size, bool)
    for take in batches:
        extra, n_pairs = dormant_pairs(
            take, x, y, cells=cells, radius=RADIUS, skip=held, listed=listed,
            out=extra, n_pairs=n_pairs,
        )  # fmt: skip
    return extra[0][:n_pairs], extra[1][:n_pairs]


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_the_pruned_list_leaves_out_exactly_the_held_pairs(seed):
    x, y, held, cells, _ = _columns(seed)
    truth = _brute(x, y)
    pruned = _pairs_of(build_pair_list(x, y, cells=cells, radius=RADIUS, skip=held))
    both_held = {(i, j) for i, j in truth if held[i] and held[j]}
    assert both_held  # the case is not empty
    assert pruned == truth - both_held


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_woken_columns_get_back_their_left_out_pairs_once(seed):
    x, y, held, cells, rng = _columns(seed)
    truth = _brute(x, y)
    # wake a third of the held columns, in three batches of random order
    woken = held & (rng.uniform(size=x.size) < 0.33)
    idx = rng.permutation(np.flatnonzero(woken))
    batches = []
    for part in np.array_split(idx, 3):
        take = np.zeros(x.size, bool)
        take[part] = True
        batches.append(take)
    batches.append(batches[0])  # waking a column again lists nothing new
    # and a column not held is not a source of left-out pairs
    batches.append(~held)
    a, b = _wake(x, y, held, cells, batches)
    got = [tuple(sorted((int(i), int(j)))) for i, j in zip(a, b, strict=True)]
    want = {(i, j) for i, j in truth if held[i] and held[j] and (woken[i] or woken[j])}
    assert len(got) == len(set(got))  # each pair once
    assert set(got) == want
    assert len(want) > 20


def test_interaction_on_the_pruned_list_and_the_woken_pairs_is_the_full_one():
    x, y, held, cells, rng = _columns(4)
    n = x.size
    volume = rng.uniform(2.0, 8.0, n)
    h0 = rng.uniform(0.5, 2.0, n)
    woken = held & (rng.uniform(size=n) < 0.3)
    frozen = held & ~woken
    kw = dict(d0=1.0, d_lim=D_LIM, k0=0.5, alpha=0.6, gravity=9.81, kappa=1.0)
    full = build_pair_list(x, y, cells=cells, radius=RADIUS)
    pruned = build_pair_list(x, y, cells=cells, radius=RADIUS, skip=held)
    extra = _wake(x, y, held, cells, [woken])
    sentinel = 123.0
    outs = []
    for pairs, more in ((full, None), (pruned, extra)):
        out = (np.full(n, sentinel), np.full(n, sentinel), np.full(n, sentinel))
        pair_interaction(
            x, y, volume, h0, pairs=pairs, frozen=frozen, extra=more, out=out, **kw
        )
        outs.append(out)
    for name, a, b in zip("ax ay h".split(), *outs, strict=True):
        np.testing.assert_allclose(a[~frozen], b[~frozen], rtol=1e-12, atol=1e-12,
                                   err_msg=name)  # fmt: skip
        assert np.all(b[frozen] == sentinel), name  # left as they were
    # the woken columns do feel the held ones: without the pairs found
    # back their heights would be lower
    out = (np.zeros(n), np.zeros(n), np.zeros(n))
    pair_interaction(x, y, volume, h0, pairs=pruned, frozen=frozen, out=out, **kw)
    assert np.all(out[2][woken] <= outs[0][2][woken] + 1e-12)
    assert np.any(out[2][woken] < outs[0][2][woken] - 1e-6)


def test_the_rest_test_on_the_pruned_list_and_the_woken_pairs_is_the_full_one():
    x, y, held, cells, rng = _columns(5)
    n = x.size
    on = np.ones(n, bool)
    woken = held & (rng.uniform(size=n) < 0.3)
    full = build_pair_list(x, y, cells=cells, radius=RADIUS)
    pruned = build_pair_list(x, y, cells=cells, radius=RADIUS, skip=held)
    extra = _wake(x, y, held, cells, [woken])
    # held columns stay still; some of the others and of the woken move
    moving = ~(held & ~woken) & (rng.uniform(size=n) < 0.1)
    vx = np.where(moving, 0.3, 0.0)
    results = []
    for pairs, more in ((full, None), (pruned, extra)):
        rested = np.zeros(n, bool)
        resting_columns(vx, 0 * vx, on, pairs=pairs, rested=rested, extra=more)
        frozen, count = resting_columns(
            vx, 0 * vx, on, pairs=pairs, rested=rested, extra=more
        )
        results.append((frozen.copy(), count))
    np.testing.assert_array_equal(results[0][0], results[1][0])
    assert results[0][1] == results[1][1]
    # some held columns were woken by a woken neighbour that moves
    assert np.any(held & ~woken & ~results[0][0])
