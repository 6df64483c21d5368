"""Manifests, bit-identical reproduction, and nothing lost on interruption."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from landlab_dipm.manifest import sha256_file
from landlab_dipm.workflow import run_area

ROOT = Path(__file__).resolve().parents[2]
CLI = ROOT / "pipelines" / "run_area.py"


def test_manifest_records_inputs_parameters_versions(tiny_area, tmp_path):
    res = run_area(tiny_area, out_dir=tmp_path / "out", manning_n=0.12)
    m = json.loads((res.out_dir / "manifest.json").read_text())
    assert m["area"] == "tiny"
    assert set(m["inputs"]) == {
        "area.toml",
        "dem.tif",
        "failures.gpkg",
        "observed.gpkg",
        "covariates/landcover.tif",
    }
    for rel, digest in m["inputs"].items():
        assert digest == sha256_file(tiny_area / rel)
    assert m["parameters"]["manning_n"] == 0.12
    assert m["versions"]["numpy"] and m["versions"]["landlab"]
    assert "commit" in m["git"]
    assert m["started"] <= m["finished"]
    for name, digest in m["outputs"].items():
        assert digest == sha256_file(res.out_dir / name)
    assert "max_flow_depth.tif" in m["outputs"]


def test_reproduce_is_bit_identical(tiny_area, tmp_path):
    out = tmp_path / "out"
    run_area(tiny_area, out_dir=out, critical_angle_deg=7.0)
    r = subprocess.run(
        [
            sys.executable,
            str(CLI),
            "--reproduce",
            str(out / "manifest.json"),
            "--out",
            str(tmp_path / "again"),
            "--quiet",
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert r.returncode == 0, r.stderr
    assert "all rasters bit-identical" in r.stdout
    for f in out.glob("*.tif"):
        assert sha256_file(f) == sha256_file(tmp_path / "again" / f.name)


def test_reproduce_refuses_changed_inputs(tiny_area, tmp_path):
    out = tmp_path / "out"
    run_area(tiny_area, out_dir=out)
    with open(tiny_area / "area.toml", "a") as f:
        f.write("# edited\n")
    r = subprocess.run(
        [
            sys.executable,
            str(CLI),
            "--reproduce",
            str(out / "manifest.json"),
            "--quiet",
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert r.returncode == 2
    assert "area.toml has changed" in r.stderr.strip()


def test_failure_mid_write_leaves_previous_outputs(tiny_area, tmp_path, monkeypatch):
    import landlab_dipm.run_outputs as wf  # the outputs' writer

    out = tmp_path / "out"
    run_area(tiny_area, out_dir=out)
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    real = wf.write_geotiff
    calls = {"n": 0}

    def flaky(*args, **kwargs):
        calls["n"] += 1
        if calls["n"] == 3:
            raise OSError("No space left on device")
        return real(*args, **kwargs)

    monkeypatch.setattr(wf, "write_geotiff", flaky)
    with pytest.raises(OSError, match="No space"):
        run_area(tiny_area, out_dir=out, manning_n=0.2)
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]


def _default_sigint():
    """In the child before exec: SIGINT unblocked and at its default, as in a
    terminal. The signal mask and an ignored SIGINT are inherited, and under
    ``pytest -n 2`` the test process had SIGINT blocked or ignored by then
    (the run went on to exit 0 on a clean-clone CI run, twice)."""
    signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def test_sigint_leaves_previous_outputs_and_no_partial_files(tiny_area, tmp_path):
    out = tmp_path / "out"
    run_area(tiny_area, out_dir=out)
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    # Fine particles make the run last long enough to be interrupted mid-way.
    proc = subprocess.Popen(
        [
            sys.executable,
            str(CLI),
            str(tiny_area),
            "--out",
            str(out),
            "--spacing",
            "0.6",
            "--max-time",
            "600",
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        cwd=ROOT,
        preexec_fn=_default_sigint,
    )
    seen = ""
    deadline = time.monotonic() + 120
    while "DIPM" not in seen and time.monotonic() < deadline:
        chunk = os.read(proc.stderr.fileno(), 256).decode(errors="replace")
        if not chunk:
            break
        seen += chunk
    assert "DIPM" in seen, seen  # the run is under way
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130
    assert "interrupted" in err
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]


def test_sigkill_mid_write_leaves_previous_outputs_in_place(tiny_area, tmp_path):
    out = tmp_path / "out"
    run_area(tiny_area, out_dir=out)
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    proc = subprocess.Popen(
        [sys.executable, str(CLI), str(tiny_area), "--out", str(out), "--quiet"],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        cwd=ROOT,
    )
    # Kill it once the new folder is being filled: a hidden sibling holding a
    # first finished file, before the swap.
    partial = []
    deadline = time.monotonic() + 240
    while not partial and proc.poll() is None and time.monotonic() < deadline:
        for d in tmp_path.glob(".out.*.tmp"):
            if any(not f.name.startswith(".") for f in d.iterdir()):
                partial.append(d)
        if not partial:
            time.sleep(0.002)
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=60)
    assert partial, "the run ended before it was caught writing"
    assert proc.returncode == -signal.SIGKILL
    # The previous output is whole and unchanged; nothing half-written in it.
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    # What the killed run wrote stays in its hidden sibling, never in place.
    left = [p for p in tmp_path.iterdir() if p not in (out, tiny_area)]
    assert left and all(p.name.startswith(".out.") for p in left), left
