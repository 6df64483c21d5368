"""The component's internal step against an independent numpy reference.

``benchmarks/reference_numpy.py`` implements the same time step from the
equations of ``docs/theory.md`` (cKDTree neighbours, vectorised numpy); here
both advance a few hundred unequal, jittered columns on a sloping random
terrain by the same fixed step 20 times, and the states, matched by the
permanent particle id, must agree to ~1e-10.
"""

import importlib.util
import math
from pathlib import Path

import numpy as np
import pytest
from landlab import RasterModelGrid

from landlab_dipm import DepthIntegratedParticleMethod
from landlab_dipm.seeding import column_area, hex_lattice

_REF = Path(__file__).resolve().parents[1] / "benchmarks" / "reference_numpy.py"
_spec = importlib.util.spec_from_file_location("reference_numpy", _REF)
ref = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(ref)

SHAPE = (40, 50)
DX = 10.0
D0 = 5.0
DT = 0.04
STEPS = 20


def random_terrain(seed):
    """A 25 / 8 degree plane with smooth random bumps of a few metres."""
    rng = np.random.default_rng(seed)
    grid = RasterModelGrid(SHAPE, xy_spacing=DX, xy_of_lower_left=(1000.0, 2000.0))
    x = grid.x_of_node - 1000.0
    y = grid.y_of_node - 2000.0
    z = 800.0 - x * math.tan(math.radians(25.0)) - y * math.tan(math.radians(8.0))
    for _ in range(6):
        kx, ky = rng.uniform(-1, 1, 2) * 2 * math.pi / rng.uniform(60.0, 200.0)
        z += rng.uniform(0.5, 3.0) * np.sin(
            kx * x + ky * y + rng.uniform(0, 2 * math.pi)
        )
    z += rng.normal(0.0, 0.05, z.size)  # rough at the cell scale too
    grid.add_field("topographic__elevation", z, at="node")
    return grid


def random_columns(seed, grid):
    """About 300 jittered hex-lattice columns of unequal height and volume."""
    rng = np.random.default_rng(seed + 1)
    cx, cy = grid.x_of_node[0] + 120.0, grid.y_of_node[0] + 200.0
    x, y = hex_lattice(cx - 45, cy - 40, cx + 45, cy + 40, D0, origin=(cx, cy))
    x = x + rng.uniform(-0.2, 0.2, x.size) * D0
    y = y + rng.uniform(-0.2, 0.2, y.size) * D0
    h0 = rng.uniform(1.0, 3.0, x.size)
    volume = h0 * column_area(D0) * rng.uniform(0.8, 1.2, x.size)
    return {"x": x, "y": y, "volume": volume, "h0": h0}


PARAMS = [
    {},
    {"k0": 1.0, "alpha": 0.7, "d_lim_ratio": 2.3, "smoothing_exponent": 0.5,
     "manning_n": 0.06, "critical_angle_deg": 15.0},
]  # fmt: skip


@pytest.mark.parametrize("params", PARAMS, ids=["defaults", "other-parameters"])
def test_component_step_matches_numpy_reference(params):
    grid = random_terrain(7)
    cols = random_columns(7, grid)
    n_cols = cols["x"].size
    assert 250 <= n_cols <= 500
    dipm = DepthIntegratedParticleMethod(grid, spacing=D0, particles=cols, **params)

    geom = (
        float(grid.x_of_node[0]),
        float(grid.y_of_node[0]),
        DX,
        SHAPE[0],
        SHAPE[1],
    )
    model = ref.ReferenceModel(
        grid.at_node["topographic__elevation"],
        geom,
        cols["x"],
        cols["y"],
        cols["volume"],
        cols["h0"],
        manning_n=params.get("manning_n", 0.1),
        critical_angle_deg=params.get("critical_angle_deg", 6.0),
        d0=D0,
        k0=params.get("k0", 0.5),
        alpha=params.get("alpha", 0.6),
        d_lim_ratio=params.get("d_lim_ratio", 2.0),
        m=params.get("smoothing_exponent", 0.0),
    )
    for _ in range(STEPS):
        assert dipm.calc_time_step() > DT  # so every step is exactly DT long
        assert dipm._substep(DT) == DT
        model.step(DT)

    p = dipm.particles
    s = model.state
    pid = p.pid
    assert np.array_equal(p.active, s["active"][pid])
    act = p.active
    assert act.sum() == n_cols  # nobody left the grid: all columns compared
    speed = np.hypot(s["vx"], s["vy"])
    assert speed.max() > 1.0  # the flow has got going
    for name in ("x", "y", "vx", "vy", "h"):
        got = p.arrays[name][act]
        want = s[name][pid[act]]
        scale = max(1.0, float(np.abs(want).max())) if name in "xy" else 1.0
        np.testing.assert_allclose(
            got, want, rtol=1e-10, atol=1e-10 * scale, err_msg=name
        )


def test_reference_pair_forces_cancel_and_lattice_reads_h0():
    """The reference alone: momentum of the pair forces, lattice height."""
    x, y = hex_lattice(0.0, 0.0, 100.0, 100.0, D0)
    rng = np.random.default_rng(3)
    vol = rng.uniform(20.0, 60.0, x.size)
    h0 = rng.uniform(1.0, 3.0, x.size)
    xj = x + rng.uniform(-1, 1, x.size)
    h, ax, ay = ref.heights_and_accelerations(
        xj, y, vol, h0, d0=D0, d_lim=2 * D0, k0=1.0, alpha=0.6, gravity=ref.GRAVITY
    )
    assert abs(np.sum(vol * ax)) < 1e-9 * np.sum(vol * np.abs(ax))
    assert abs(np.sum(vol * ay)) < 1e-9 * np.sum(vol * np.abs(ay))
    a0 = column_area(D0)
    h, _, _ = ref.heights_and_accelerations(
        x, y, np.full(x.size, 2.0 * a0), np.full(x.size, 2.0),
        d0=D0, d_lim=2 * D0, k0=1.0, alpha=0.6, gravity=ref.GRAVITY,
    )  # fmt: skip
    inner = (x > 15) & (x < 85) & (y > 15) & (y < 85)
    np.testing.assert_allclose(h[inner], 2.0, rtol=1e-12)
