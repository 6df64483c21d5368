"""A non-editable install finds the shipped samples and has the command.

Builds the wheel of the checkout (``pip wheel .``, which needs setuptools
from the package index for its isolated build) and installs it with
``--no-deps --target`` into a temporary folder; a Python started in another
temporary folder with that folder first on its path (the dependencies come
from this venv) must load the package from there, find ``tomisato`` as
package data and resolve it by name. About a minute: run with
``DIPM_SLOW_TESTS=1``.
"""

import os
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

pytestmark = pytest.mark.skipif(
    os.environ.get("DIPM_SLOW_TESTS") != "1", reason="set DIPM_SLOW_TESTS=1"
)


def test_wheel_ships_samples_and_entry_point(tmp_path):
    wheels = tmp_path / "wheels"
    subprocess.run(
        [sys.executable, "-m", "pip", "wheel", str(ROOT), "--no-deps", "-q"]
        + ["-w", str(wheels)],
        check=True,
        capture_output=True,
        timeout=600,
    )
    (wheel,) = wheels.glob("landlab_dipm-*.whl")
    names = zipfile.ZipFile(wheel).namelist()
    for area in ("tomisato", "horonai", "mtsthelens_2021"):
        assert f"landlab_dipm/data_samples/{area}/area.toml" in names
    assert "landlab_dipm/data_samples/tomisato/covariates/landcover.tif" in names
    (entry,) = [n for n in names if n.endswith("entry_points.txt")]
    text = zipfile.ZipFile(wheel).read(entry).decode()
    assert "dipm = landlab_dipm.cli.main:main" in text

    site = tmp_path / "site"
    subprocess.run(
        [sys.executable, "-m", "pip", "install", "--no-deps", "-q", "--target"]
        + [str(site), str(wheel)],
        check=True,
        capture_output=True,
        timeout=600,
    )
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    code = (
        "import landlab_dipm, landlab_dipm.io as io;"
        "print(landlab_dipm.__file__);"
        "print(io.resolve_area('tomisato', io.default_samples_dir()))"
    )
    r = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        cwd=elsewhere,
        env={**os.environ, "PYTHONPATH": str(site)},
        timeout=300,
    )
    assert r.returncode == 0, r.stderr
    package, area = r.stdout.split()
    assert Path(package).is_relative_to(site)
    assert Path(area) == site / "landlab_dipm" / "data_samples" / "tomisato"
