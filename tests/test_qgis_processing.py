"""The QGIS Processing provider (qgis_plugin/dipm_processing) runs headless.

``tests/qgis_processing_check.py`` runs in ``/usr/bin/python3`` (Debian's
python3-qgis), loads the plugin as QGIS does, and runs the ``dipm:``
algorithms with ``processing.run``; the algorithms run the package in this
test's Python (``DIPM_PYTHON``). Skipped, like tests/test_qgis.py, where that
Python cannot import ``qgis.core``.
"""

import csv
import importlib.util
import json
import shutil
import subprocess
import sys
from pathlib import Path

import matplotlib.image
import numpy as np
import pytest

from landlab_dipm.workflow import run_area

ROOT = Path(__file__).resolve().parents[1]
CHECK = ROOT / "tests" / "qgis_processing_check.py"


def _load(name, path):
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


_QGIS = _load("_qgis_test_helpers", ROOT / "tests" / "test_qgis.py")
pytestmark = [
    pytest.mark.qgis,
    pytest.mark.slow,
    # one worker runs the module's QGIS session once (pytest -n 2 --dist loadgroup)
    pytest.mark.xdist_group("qgis_processing"),
    pytest.mark.skipif(not _QGIS._OK, reason=_QGIS._WHY or "no PyQGIS"),
]


def run_jobs(tmp, jobs):
    """Run ``jobs`` in QGIS; the summary printed by the check script."""
    path = tmp / "jobs.json"
    path.write_text(json.dumps(jobs))
    env = _QGIS._clean_env(tmp)
    env["DIPM_PYTHON"] = sys.executable
    proc = subprocess.run(
        [str(_QGIS.QGIS_PYTHON), str(CHECK), str(path)],
        capture_output=True,
        text=True,
        timeout=900,
        env=env,
        cwd=tmp,
    )
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    return json.loads(proc.stdout.strip().splitlines()[-1])


@pytest.fixture(scope="module")
def qgis_run(tmp_path_factory):
    base = tmp_path_factory.mktemp("qgisproc")
    build = _load("_pipeline_conftest", ROOT / "tests" / "pipeline" / "conftest.py")
    area = build.write_area(base / "tiny")
    foreign = base / "foreign"
    foreign.mkdir()
    (foreign / "notes.txt").write_text("mine")
    jobs = [
        {
            "algorithm": "dipm:runarea",
            "parameters": {
                "AREA": str(area),
                "MANNING_N": 0.08,
                "CRITICAL_ANGLE": 7.0,
                "OUTPUT": str(base / "run"),
            },
        },
        {
            "algorithm": "dipm:sweep",
            "parameters": {
                "AREA": str(area),
                "MANNING_N": "0.05,0.2",
                "CRITICAL_ANGLE": "6",
                "PROBABILITY": True,
                "MARGIN": 100.0,
                "BEST": True,
                "WORKERS": 0,
                "OUTPUT": str(base / "sweep"),
            },
        },
        {
            "algorithm": "dipm:ensemble",
            "parameters": {
                "AREA": str(area),
                "RANGES": "manning_n=0.05:0.2,critical_angle_deg=4:10",
                "RUNS": 2,
                "OUTPUT": str(base / "ensemble"),
            },
        },
        {
            "algorithm": "dipm:diagnose",
            "parameters": {
                "AREA": str(area),
                "FOLDS": 2,
                "MINUTES": 0.1,
                "OUTPUT": str(base / "diagnosis"),
            },
        },
        {
            "algorithm": "dipm:runarea",
            "parameters": {"AREA": str(base / "nowhere"), "OUTPUT": str(base / "x")},
        },
        {
            "algorithm": "dipm:runarea",
            "parameters": {"AREA": str(area), "OUTPUT": str(foreign)},
        },
        {
            "algorithm": "dipm:sweep",
            "parameters": {
                "AREA": str(area),
                "MANNING_N": "0.3:0.03:5",
                "OUTPUT": str(base / "bad_sweep"),
            },
        },
        {
            "algorithm": "dipm:sweep",
            "parameters": {
                "AREA": str(area),
                "MANNING_N": "0.04:0.2:6",
                "CRITICAL_ANGLE": "6",
                "PROBABILITY": False,
                "OUTPUT": str(base / "canceled"),
            },
            "cancel_at_progress": True,
        },
    ]
    return base, area, run_jobs(base, jobs)


def test_the_provider_declares_its_algorithms_the_processing_way(qgis_run):
    _, _, summary = qgis_run
    algs = summary["algorithms"]
    assert set(algs) == {"dipm:runarea", "dipm:sweep", "dipm:ensemble", "dipm:diagnose"}
    run = algs["dipm:runarea"]
    assert run["parameters"] == {
        "AREA": "file",
        "MANNING_N": "number",
        "CRITICAL_ANGLE": "number",
        "EFFECTS": "string",
        "OUTPUT": "folderDestination",
    }
    assert run["outputs"]["AFFECTED"] == "outputRaster"
    assert run["outputs"]["ACCURACY_INDEX"] == "outputNumber"
    assert algs["dipm:sweep"]["outputs"]["REACH_PROBABILITY"] == "outputRaster"
    assert algs["dipm:diagnose"]["outputs"]["VERDICT"] == "outputString"


def test_the_python_of_the_package(qgis_run):
    _, _, summary = qgis_run
    assert summary["python"] == sys.executable
    # without the setting: the checkout's venv, when the plugin lives in one
    venv = ROOT / ".venv" / "bin" / "python"
    expected = str(venv) if venv.exists() else shutil.which("python3")
    assert summary["python_without_setting"] == expected


def test_run_area_in_qgis_equals_run_area_here(qgis_run, tmp_path):
    base, area, summary = qgis_run
    job = summary["jobs"][0]
    assert "error" not in job, job
    out = job["outputs"]
    direct = run_area(
        area, out_dir=tmp_path / "direct", manning_n=0.08, critical_angle_deg=7.0
    )
    assert out["ACCURACY_INDEX"] == pytest.approx(direct.summary["accuracy_index"])
    for key in ("AFFECTED", "ERROR_CLASSES", "MAX_FLOW_DEPTH", "DEPOSIT_THICKNESS"):
        assert Path(out[key]).is_file() and Path(out[key]).parent == base / "run"
    scores = json.loads(Path(out["SCORES"]).read_text())
    assert scores["parameters"]["manning_n"] == 0.08
    assert job["progress"] and job["progress"][-1] == 100.0


def test_sweep_in_qgis_writes_calibration_probability_and_best(qgis_run):
    base, _, summary = qgis_run
    job = summary["jobs"][1]
    assert "error" not in job, job
    out = job["outputs"]
    folder = base / "sweep" / "tiny"
    assert out["FOLDER"] == str(folder)
    rows = list(csv.DictReader((folder / "sweep.csv").open()))
    accs = [float(r["accuracy_index"]) for r in rows]
    assert len(rows) == 2 and out["BEST_ACCURACY"] == pytest.approx(max(accs))
    prob = json.loads(Path(out["PROBABILITY_JSON"]).read_text())
    assert prob["runs"] == 2 and out["AUROC"] == pytest.approx(prob["auroc"]["reached"])
    cal = json.loads(Path(out["CALIBRATION"]).read_text())
    assert cal["probability"]["auroc"] == prob["auroc"]
    assert Path(out["REACH_PROBABILITY"]).is_file()
    best = json.loads((Path(out["BEST_FOLDER"]) / "scores.json").read_text())
    assert best["accuracy_index"] == pytest.approx(max(accs))


def test_ensemble_and_diagnosis_in_qgis(qgis_run):
    base, _, summary = qgis_run
    ens, diag = summary["jobs"][2], summary["jobs"][3]
    assert "error" not in ens and "error" not in diag, (ens, diag)
    prob = json.loads(Path(ens["outputs"]["PROBABILITY_JSON"]).read_text())
    assert prob["runs"] == 2 and prob["set"]["method"] == "latin_hypercube"
    rows = Path(ens["outputs"]["ENSEMBLE_CSV"]).read_text().splitlines()
    assert len(rows) == 3
    report = json.loads(Path(diag["outputs"]["DIAGNOSIS_JSON"]).read_text())
    assert diag["outputs"]["VERDICT"] == report["verdict"]["text"]
    assert Path(diag["outputs"]["REPORT"]).is_file()


def test_bad_input_is_a_one_line_processing_error(qgis_run):
    base, _, summary = qgis_run
    missing, foreign, backwards = (j.get("error") for j in summary["jobs"][4:7])
    assert missing == f"AREA {str(base / 'nowhere')!r}: is not a folder"
    assert "is not empty and holds no DIPM outputs" in foreign
    assert (base / "foreign" / "notes.txt").read_text() == "mine"
    assert sorted(p.name for p in (base / "foreign").iterdir()) == ["notes.txt"]
    assert backwards == (
        "dipm sweep: manning_n: range '0.3:0.03:5' runs backwards (lo 0.3 >= hi 0.03)"
    )
    for err in (missing, foreign, backwards):
        assert "\n" not in err


def test_probability_map_opens_styled_and_renders_in_qgis(qgis_run):
    base, area, summary = qgis_run
    probdir = Path(summary["jobs"][1]["outputs"]["PROBABILITY_JSON"]).parent
    png = base / "probability.png"
    proc = subprocess.run(
        [
            str(_QGIS.QGIS_PYTHON),
            str(ROOT / "tests" / "qgis_probability_map.py"),
            str(probdir),
            str(png),
            "--dem",
            str(area / "dem.tif"),
            "--observed",
            str(area / "observed.gpkg"),
        ],
        capture_output=True,
        text=True,
        timeout=600,
        env=_QGIS._clean_env(base),
        cwd=base,
    )
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    report = json.loads(proc.stdout)
    assert report["errors"] == []
    names = {"reach_probability.tif", "deposit_probability.tif"}
    assert set(report["rasters"]) == names
    for info in report["rasters"].values():
        assert info["renderer"] == "singlebandpseudocolor" and info["zero_transparent"]
        assert [r["value"] for r in info["ramp"]] == [0.0, 0.25, 0.5, 0.75, 1.0]
    image = matplotlib.image.imread(png)
    assert image.shape[1] == 800
    # the ramp's darkest red (#bd0026) is drawn where every run reached
    dark_red = np.array([0xBD, 0x00, 0x26]) / 255
    red = np.abs(image[..., :3] - dark_red).max(axis=2) < 0.2
    assert red.sum() > 50


def test_cancel_stops_the_run_and_keeps_the_finished_runs(qgis_run):
    base, _, summary = qgis_run
    job = summary["jobs"][7]
    assert job["error"] == "dipm sweep: canceled"
    assert 0 < job["progress"][0] < 100
    cached = list((base / "canceled" / "tiny" / "cache").glob("*.json"))
    assert 1 <= len(cached) < 6
    assert not (base / "canceled" / "tiny" / "calibration.json").exists()
