"""The end-to-end pipeline on a small area folder, and its CLI."""

import json
import subprocess
import sys
from pathlib import Path

import geopandas as gpd
import numpy as np
import pyogrio
import pytest
import rasterio
from rio_cogeo.cogeo import cog_validate

from landlab_dipm.workflow import run_area

ROOT = Path(__file__).resolve().parents[2]
CLI = ROOT / "pipelines" / "run_area.py"


@pytest.fixture(scope="module")
def result(tmp_path_factory):
    from conftest import write_area

    base = tmp_path_factory.mktemp("run")
    area = write_area(base / "tiny")
    return run_area(area, out_dir=base / "out"), area


def test_outputs_complete_and_georeferenced(result):
    res, area = result
    out = res.out_dir
    with rasterio.open(area / "dem.tif") as dem:
        crs, transform, shape = dem.crs, dem.transform, dem.shape
    for name in (
        "max_flow_depth",
        "max_speed",
        "deposit_thickness",
        "affected",
        "error_classes",
    ):
        with rasterio.open(out / f"{name}.tif") as src:
            assert src.crs == crs and src.transform == transform
            assert src.shape == shape
            assert src.nodata is not None
            assert src.compression.name.lower() == "deflate"
            assert src.profile["tiled"]
            assert src.tags(ns="IMAGE_STRUCTURE")["LAYOUT"] == "COG", name
            assert src.descriptions[0] and src.units[0], name
        valid, errors, _ = cog_validate(str(out / f"{name}.tif"), quiet=True)
        assert valid and not errors, (name, errors)
    for name, units in (
        ("max_flow_depth", "m"),
        ("max_speed", "m/s"),
        ("deposit_thickness", "m"),
    ):
        with rasterio.open(out / f"{name}.tif") as src:
            assert src.units == (units,)
        qml = (out / f"{name}.qml").read_text()
        assert 'type="singlebandpseudocolor"' in qml
        assert 'min="0" max="0" percentTransparent="100"' in qml
        assert f'label="0 {units}"' in qml
    with rasterio.open(out / "error_classes.tif") as src:
        assert src.dtypes[0] == "uint8" and src.colormap(1)[1][:3] == (26, 150, 65)
    assert (out / "error_classes.qml").read_text().startswith("<!DOCTYPE qgis")
    layers = {name for name, _ in pyogrio.list_layers(out / "results.gpkg")}
    assert {
        "failures",
        "particle_tracks",
        "affected_area",
        "false_positive",
        "false_negative",
    } <= layers
    with pytest.warns(UserWarning, match="Measured"):  # pyogrio reads M as 2D
        tracks = gpd.read_file(out / "results.gpkg", layer="particle_tracks")
    assert len(tracks) > 0 and tracks.crs == crs
    assert tracks.geometry.geom_type.eq("LineString").all()
    assert (tracks["t_end_s"] > tracks["t_start_s"]).all()
    positions = gpd.read_file(out / "results.gpkg", layer="particle_positions")
    assert positions["time"].dtype.kind == "M" and positions["t_s"].min() == 0.0
    assert set(positions["pid"]) == set(tracks["pid"])
    fp = gpd.read_file(out / "results.gpkg", layer="false_positive")
    assert {"landcover_majority", "landcover_majority_share"} <= set(fp.columns)
    assert "landcover_mean" not in fp.columns
    assert (out / "map.png").stat().st_size > 10_000
    assert not [p for p in out.iterdir() if p.name.startswith(".")]


def test_scores_json_contract(result):
    res, _ = result
    s = json.loads((res.out_dir / "scores.json").read_text())
    assert s["area"] == "tiny"
    assert s["parameters"]["manning_n"] == 0.1
    assert s["parameters"]["critical_angle_deg"] == 6.0
    c = s["confusion"]
    assert set(c) == {"tp", "fp", "fn", "tn"}
    assert s["accuracy_index"] == pytest.approx(
        100 * c["tp"] / (c["tp"] + c["fp"] + c["fn"])
    )
    assert len(s["per_failure"]) == 1
    assert c["tp"] + c["fp"] + c["fn"] + c["tn"] == 40 * 60


def test_affected_raster_matches_scores(result):
    res, _ = result
    with rasterio.open(res.out_dir / "affected.tif") as src:
        aff = src.read(1)
    with rasterio.open(res.out_dir / "error_classes.tif") as src:
        cls = src.read(1)
    assert np.array_equal(aff == 1, (cls == 1) | (cls == 2))


def test_flow_ran_downhill_and_stopped(result):
    res, _ = result
    dipm = res.component
    assert dipm.at_rest
    with rasterio.open(res.out_dir / "deposit_thickness.tif") as src:
        dep = src.read(1)
        cols = np.nonzero(dep > 0.05)[1]
    # The deposit lies beyond the slope foot (x > 300 m, column 30).
    assert np.median(cols) > 25
    assert dep.sum() * 100 == pytest.approx(dipm.particles.volume.sum(), rel=1e-5)


def test_cli_runs_and_prints_accuracy(tmp_path):
    from conftest import write_area

    area = write_area(tmp_path / "a")
    out = tmp_path / "o"
    r = subprocess.run(
        [
            sys.executable,
            str(CLI),
            str(area),
            "--out",
            str(out),
            "--manning-n",
            "0.2",
            "--critical-angle",
            "8",
            "--tracks",
            "none",
            "--quiet",
        ],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=300,
    )
    assert r.returncode == 0, r.stderr
    assert "accuracy index" in r.stdout
    assert "as r.avaflow reports it: CSI " in r.stdout
    s = json.loads((out / "scores.json").read_text())
    assert s["parameters"]["manning_n"] == 0.2
    assert s["parameters"]["critical_angle_deg"] == 8.0
    layers = {name for name, _ in pyogrio.list_layers(out / "results.gpkg")}
    assert "failures" in layers and "particle_tracks" not in layers
    assert "particle_positions" not in layers


def test_cli_help():
    r = subprocess.run(
        [sys.executable, str(CLI), "--help"], capture_output=True, text=True, timeout=60
    )
    assert r.returncode == 0 and "--manning-n" in r.stdout


@pytest.mark.parametrize(
    "args, fragment",
    [
        (["no_such_area"], "no_such_area"),
        (["{area}", "--manning-n", "-1"], "manning_n"),
        (["{area}", "--critical-angle", "95"], "critical_angle_deg"),
    ],
)
def test_cli_bad_input_one_line_and_nothing_written(tmp_path, args, fragment):
    from conftest import write_area

    area = write_area(tmp_path / "a")
    out = tmp_path / "o"
    argv = [a.format(area=area) for a in args] + ["--out", str(out), "--quiet"]
    r = subprocess.run(
        [sys.executable, str(CLI), *argv],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=120,
    )
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and fragment in lines[0]
    assert not out.exists()


def test_failed_run_keeps_previous_outputs(tmp_path, monkeypatch):
    from conftest import write_area

    import landlab_dipm.run_outputs as wf  # the outputs' writer

    area = write_area(tmp_path / "a")
    out = tmp_path / "o"
    run_area(area, out_dir=out)
    before = {p.name: p.read_bytes() for p in out.iterdir()}

    def boom(*a, **k):
        raise RuntimeError("disk full")

    monkeypatch.setattr(wf, "track_lines", boom)
    with pytest.raises(RuntimeError):
        run_area(area, out_dir=out, manning_n=0.3)
    after = {p.name: p.read_bytes() for p in out.iterdir()}
    assert after == before
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".")] == []
