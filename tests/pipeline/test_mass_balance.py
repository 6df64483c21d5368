"""The volume account closes: released = deposited + in motion + outflow.

The released volume is written down independently of the code: the failure
polygons' area times their depth (the seeding shares exactly that volume out).
"""

import json
import math
import os

import numpy as np
import pytest
import rasterio

from landlab_dipm.io import load_area
from landlab_dipm.workflow import run_area

TOL = 1e-9
SLOW = os.environ.get("DIPM_SLOW_TESTS") == "1"


def hand_released(area_dir):
    """Sum of polygon area x depth, from the files (not the seeding)."""
    area = load_area(area_dir)
    f = area.failures
    return float(sum(g.area * d for g, d in zip(f.geometry, f["depth_m"], strict=True)))


def closes(mb, released):
    parts = (
        mb["deposited_m3"]
        + mb["in_motion_m3"]
        + mb["outflow_grid_edge_m3"]
        + mb["outflow_nodata_m3"]
    )
    assert mb["released_m3"] == pytest.approx(released, rel=TOL)
    assert abs(released - parts) <= TOL * released
    assert mb["relative_residual"] <= TOL


def _edit_dem(area_dir, edit):
    with rasterio.open(area_dir / "dem.tif") as src:
        data, prof = src.read(1), src.profile
    data = edit(data, prof)
    with rasterio.open(area_dir / "dem.tif", "w", **prof) as dst:
        dst.write(data.astype(prof["dtype"]), 1)


def test_tiny_area_balance_in_scores_and_console(tiny_area, tmp_path, capsys):
    import importlib.util
    from pathlib import Path

    released = 60.0 * 60.0 * 2.0  # the failure box, 2 m deep
    assert hand_released(tiny_area) == pytest.approx(released)
    spec = importlib.util.spec_from_file_location(
        "_run_area", Path(__file__).resolve().parents[2] / "pipelines" / "run_area.py"
    )
    cli = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(cli)
    assert cli.main([str(tiny_area), "--out", str(tmp_path / "out"), "--quiet"]) == 0
    scores = json.loads((tmp_path / "out" / "scores.json").read_text())
    closes(scores["mass_balance"], released)
    assert scores["run"]["released_volume_m3"] == pytest.approx(released, rel=TOL)
    assert "volume: released 7200 m3 = deposited" in capsys.readouterr().out


def test_outflow_over_the_grid_edge_is_not_counted_twice(tiny_area, tmp_path):
    # a slope all the way to the right edge: part of the flow leaves the grid
    def slope(data, prof):
        x = 10.0 * (np.arange(data.shape[1]) + 0.5)
        return np.tile((600.0 - x) * math.tan(math.radians(30)), (data.shape[0], 1))

    _edit_dem(tiny_area, slope)
    res = run_area(tiny_area, out_dir=tmp_path / "out", critical_angle_deg=2.0)
    mb = res.mass_balance
    assert mb["outflow_grid_edge_m3"] > 0.05 * 7200.0
    closes(mb, 7200.0)
    n_seeded = res.summary["run"]["n_particles"]
    assert n_seeded == mb["n_columns"] and n_seeded < 7200 / 2.0 / 25.0 * 1.1


def _hole_on_path(area_dir, policy):
    def hole(data, prof):
        data[17:24, 15:22] = prof["nodata"]  # 7 x 7 cells downhill of the failure
        return data

    _edit_dem(area_dir, hole)
    text = (area_dir / "area.toml").read_text()
    (area_dir / "area.toml").write_text(
        text.replace("[failures]", f'[dem]\nnodata = "{policy}"\n\n[failures]')
    )


def test_volume_into_a_nodata_sink_is_reported_apart(tiny_area, tmp_path):
    _hole_on_path(tiny_area, "sink")
    mb = run_area(tiny_area, out_dir=tmp_path / "out").mass_balance
    assert mb["outflow_nodata_m3"] > 0 and mb["outflow_grid_edge_m3"] == 0
    closes(mb, 7200.0)


def test_a_nodata_wall_loses_nothing(tiny_area, tmp_path):
    _hole_on_path(tiny_area, "wall")
    mb = run_area(tiny_area, out_dir=tmp_path / "out").mass_balance
    assert mb["outflow_nodata_m3"] == 0 and mb["outflow_grid_edge_m3"] == 0
    closes(mb, 7200.0)


@pytest.mark.skipif(not SLOW, reason="the samples take minutes: DIPM_SLOW_TESTS=1")
@pytest.mark.parametrize("name", ["tomisato", "horonai", "mtsthelens_2021"])
def test_balance_closes_on_every_sample(name, tmp_path):
    res = run_area(name, out_dir=tmp_path / name)
    closes(res.mass_balance, hand_released(res.area.config.root))
