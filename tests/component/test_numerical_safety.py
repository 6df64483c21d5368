"""Numerical safety: bounded displacement per step, non-finite state caught,
and properties that hold on random terrains and parameters."""

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from landlab import RasterModelGrid

from landlab_dipm import DepthIntegratedParticleMethod
from landlab_dipm.seeding import column_area, hex_lattice


def _random_terrain(seed, shape=(24, 24), dx=10.0, relief=80.0):
    rng = np.random.default_rng(seed)
    grid = RasterModelGrid(shape, xy_spacing=dx)
    x, y = grid.x_of_node / (shape[1] * dx), grid.y_of_node / (shape[0] * dx)
    z = np.zeros_like(x)
    for _ in range(4):
        kx, ky, ph = rng.uniform(0.5, 3.0), rng.uniform(0.5, 3.0), rng.uniform(0, 6)
        z += rng.uniform(0.2, 1.0) * np.sin(2 * np.pi * (kx * x + ky * y) + ph)
    grid.add_field("topographic__elevation", relief * z + 200.0, at="node")
    return grid, rng


def _patch(rng, grid, d0):
    cx = rng.uniform(60, grid.x_of_node.max() - 60)
    cy = rng.uniform(60, grid.y_of_node.max() - 60)
    r = rng.uniform(10, 40)
    x, y = hex_lattice(cx - r, cy - r, cx + r, cy + r, d0)
    keep = np.hypot(x - cx, y - cy) <= r
    x, y = x[keep], y[keep]
    h0 = rng.uniform(0.5, 3.0)
    return {
        "x": x,
        "y": y,
        "volume": np.full(x.size, h0 * column_area(d0)),
        "h0": np.full(x.size, h0),
        "source": np.zeros(x.size, np.int64),
    }


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    seed=st.integers(0, 10_000),
    n=st.floats(0.01, 0.5),
    icr=st.floats(0.0, 30.0),
    courant=st.floats(0.05, 1.0),
)
def test_displacement_per_step_never_exceeds_courant_spacing(seed, n, icr, courant):
    grid, rng = _random_terrain(seed)
    d0 = 5.0
    parts = _patch(rng, grid, d0)
    dipm = DepthIntegratedParticleMethod(
        grid,
        manning_n=n,
        critical_angle_deg=icr,
        courant=courant,
        particles=parts,
        reorder_interval=10**9,
    )
    p = dipm.particles
    p.vx[:] = rng.normal(0, 15, p.size)  # violent start
    p.vy[:] = rng.normal(0, 15, p.size)
    for _ in range(30):
        # The step stores particles in cell order: match them by id.
        before = np.empty((p.size, 2))
        before[p.pid] = np.column_stack([p.x, p.y])
        dipm._substep(10.0)
        p = dipm.particles
        moved = np.hypot(p.x - before[p.pid, 0], p.y - before[p.pid, 1])
        assert moved[p.active].max() <= courant * d0 * (1 + 1e-9)


@settings(max_examples=8, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 10_000), n=st.floats(0.02, 0.4), icr=st.floats(1.0, 20.0))
def test_random_runs_conserve_volume_and_cover_sources(seed, n, icr):
    grid, rng = _random_terrain(seed)
    parts = _patch(rng, grid, 5.0)
    dipm = DepthIntegratedParticleMethod(
        grid, manning_n=n, critical_angle_deg=icr, particles=parts
    )
    # the source's nodes: those at least d0 inside the disc of columns, whose
    # cells the columns' squares (side about 0.93 d0, reaching half of that
    # beyond the outermost column) cover by more than half at the start, at
    # a depth h0 >= 0.5 m over the affected depth (the rule of
    # landslide__affected)
    cx, cy = parts["x"].mean(), parts["y"].mean()
    reach = np.hypot(parts["x"] - cx, parts["y"] - cy).max()
    dist = np.hypot(grid.x_of_node - cx, grid.y_of_node - cy)
    src_nodes = np.flatnonzero(dist <= reach - 5.0)
    v0 = parts["volume"].sum()
    dipm.run_until_rest(max_time=120.0)
    p = dipm.particles
    for name in ("x", "y", "vx", "vy", "h"):
        assert np.all(np.isfinite(getattr(p, name)[p.active]))
    assert p.total_volume() + dipm.outflow_volume == pytest.approx(v0, rel=1e-12)
    affected = grid.at_node["landslide__affected"]
    assert affected[src_nodes].all()
    assert np.all(grid.at_node["landslide__max_flow_depth"] >= 0)


def test_non_finite_state_is_reported_with_step_time_particle_position():
    grid, rng = _random_terrain(3)
    dipm = DepthIntegratedParticleMethod(grid, particles=_patch(rng, grid, 5.0))
    dipm.run_one_step(2.0)
    k = 3
    dipm.particles.vx[k] = math.inf
    pid = int(dipm.particles.pid[k])
    with pytest.raises(FloatingPointError) as err:
        dipm.run_one_step(1.0)
    msg = str(err.value)
    assert f"particle {pid}" in msg and "step" in msg and "t=" in msg
    assert "(" in msg and "velocity" in msg
