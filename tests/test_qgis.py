"""The pipeline's outputs open, style and render in real QGIS (system PyQGIS).

Runs ``tests/qgis_check.py`` with ``/usr/bin/python3`` (Debian's python3-qgis,
QGIS 3.22 here), offscreen, with a throw-away HOME for the QGIS profile.
Skipped only when that Python cannot import ``qgis.core``.
"""

import importlib.util
import json
import os
import shutil
import subprocess
from pathlib import Path

import matplotlib.image
import numpy as np
import pytest
import rasterio

from landlab_dipm.workflow import run_area

ROOT = Path(__file__).resolve().parents[1]
CHECK = ROOT / "tests" / "qgis_check.py"
QGIS_PYTHON = Path("/usr/bin/python3")


def _clean_env(tmp):
    """The environment for the system Python: offscreen, a private HOME."""
    env = {
        k: v
        for k, v in os.environ.items()
        if k not in ("PYTHONPATH", "PYTHONHOME", "VIRTUAL_ENV")
    }
    home, runtime = tmp / "home", tmp / "xdg"
    home.mkdir(exist_ok=True)
    runtime.mkdir(mode=0o700, exist_ok=True)
    env.update(QT_QPA_PLATFORM="offscreen", HOME=str(home))
    env["XDG_RUNTIME_DIR"] = str(runtime)
    return env


def _qgis_available():
    if not QGIS_PYTHON.exists():
        return False, f"{QGIS_PYTHON} does not exist"
    try:
        probe = subprocess.run(
            [str(QGIS_PYTHON), "-c", "import qgis.core"],
            capture_output=True,
            text=True,
            timeout=120,
            env={k: v for k, v in os.environ.items() if k != "PYTHONPATH"},
        )
    except (OSError, subprocess.TimeoutExpired) as exc:
        return False, f"{QGIS_PYTHON} -c 'import qgis.core' failed: {exc}"
    if probe.returncode != 0:
        last = (probe.stderr.strip().splitlines() or ["no message"])[-1]
        return False, f"{QGIS_PYTHON} cannot import qgis.core ({last})"
    return True, ""


_OK, _WHY = _qgis_available()
pytestmark = [
    pytest.mark.qgis,
    pytest.mark.skipif(not _OK, reason=_WHY or "no PyQGIS"),
]


def _write_area(root):
    """tests/pipeline/conftest.py::write_area, loaded from its file."""
    path = ROOT / "tests" / "pipeline" / "conftest.py"
    spec = importlib.util.spec_from_file_location("_pipeline_conftest", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.write_area(root)


def qgis_check(out_dir, png, tmp, *extra):
    return subprocess.run(
        [str(QGIS_PYTHON), str(CHECK), str(out_dir), str(png), *map(str, extra)],
        capture_output=True,
        text=True,
        timeout=600,
        env=_clean_env(tmp),
        cwd=tmp,
    )


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    base = tmp_path_factory.mktemp("qgis")
    area = _write_area(base / "tiny")
    res = run_area(area, out_dir=base / "out")
    return base, area, res.out_dir


def test_outputs_open_style_and_render_in_qgis(run):
    base, area, out = run
    png = base / "map.png"
    proc = qgis_check(out, png, base, "--dem", area / "dem.tif")
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    summary = json.loads(proc.stdout)
    assert summary["errors"] == []
    with rasterio.open(area / "dem.tif") as dem:
        crs, bounds = f"EPSG:{dem.crs.to_epsg()}", list(dem.bounds)
    assert summary["reference"]["crs"] == crs == "EPSG:6680"
    tifs = {p.name for p in out.glob("*.tif")}
    assert set(summary["rasters"]) == tifs
    assert {"error_classes.tif", "affected.tif", "max_flow_depth.tif"} <= tifs
    for name, info in summary["rasters"].items():
        assert info["valid"] and info["crs"] == crs, name
        np.testing.assert_allclose(info["extent"], bounds, atol=1e-6, rtol=0)
    for name in ("error_classes.tif", "affected.tif"):
        info = summary["rasters"][name]
        assert info["style"]["ok"] and info["renderer"] == "paletted", name
    for name, units in (
        ("max_flow_depth.tif", "m"),
        ("max_speed.tif", "m/s"),
        ("deposit_thickness.tif", "m"),
    ):
        info = summary["rasters"][name]
        assert info["style"]["ok"], name
        assert info["renderer"] == "singlebandpseudocolor", name
        assert info["zero_transparent"], name
        assert all(i["label"].endswith(f" {units}") for i in info["ramp"]), name
    labels = [c["label"] for c in summary["rasters"]["error_classes.tif"]["classes"]]
    assert labels == ["TP", "FP", "FN", "TN"]
    assert {"failures", "particle_tracks", "observed"} <= set(summary["vectors"])
    for name, info in summary["vectors"].items():
        assert info["valid"] and info["crs"] == crs, name
    assert summary["vectors"]["particle_tracks"]["features"] > 0
    # time at every vertex: QGIS reads the M values and the date-time field
    tracks = summary["vectors"]["particle_tracks"]
    assert tracks["has_m"] and tracks["wkb_type"] == "LineStringM", tracks
    assert summary["vectors"]["particle_positions"]["datetime_fields"] == ["time"]
    assert png.is_file() and summary["png"] == str(png)
    image = matplotlib.image.imread(png)
    colours = np.unique(image[..., :3].reshape(-1, 3), axis=0)
    assert len(colours) > 1, "the rendered map is blank"
    assert image.shape[1] == 800 and image.shape[0] == summary["png_size"][1]
    sidecars = list(out.glob("*.aux.xml")) + list(area.glob("*.aux.xml"))
    assert sidecars == [], "the check wrote beside what it checked"


def test_broken_outputs_fail_the_check(run, tmp_path):
    _, area, out = run
    broken = tmp_path / "out"
    shutil.copytree(out, broken)
    (broken / "affected.qml").write_text("<qgis><not a style")
    with rasterio.open(broken / "max_speed.tif") as src:
        profile, band = src.profile, src.read(1)
    profile.update(crs="EPSG:32654")
    with rasterio.open(broken / "elsewhere.tif", "w", **profile) as dst:
        dst.write(band, 1)
    proc = qgis_check(broken, tmp_path / "map.png", tmp_path, "--dem", area / "dem.tif")
    assert proc.returncode == 1, proc.stderr[-3000:]
    errors = json.loads(proc.stdout)["errors"]
    assert any(e.startswith("affected.qml: loadNamedStyle failed") for e in errors)
    assert any(e.startswith("elsewhere.tif: CRS EPSG:32654") for e in errors)
