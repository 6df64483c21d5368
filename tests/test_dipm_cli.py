"""The installed ``dipm`` command: subcommands, from any folder, shipped samples.

The ``dipm`` entry point is the venv's (``pip install -e .`` or ``pip install
.`` writes it beside the Python running the tests). Every call runs in a fresh
temporary working folder, so nothing may depend on the repository being the
current folder.
"""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from landlab_dipm.cli.main import COMMANDS, main

DIPM = Path(sys.executable).parent / "dipm"
ROOT = Path(__file__).resolve().parents[1]

pytestmark = pytest.mark.skipif(
    not DIPM.is_file(), reason="the dipm entry point is not installed"
)


def dipm(*args, cwd, timeout=300):
    return subprocess.run(
        [str(DIPM), *map(str, args)],
        capture_output=True,
        text=True,
        cwd=cwd,
        timeout=timeout,
    )


def test_help_lists_every_command(tmp_path):
    r = dipm("--help", cwd=tmp_path)
    assert r.returncode == 0
    for name in ("run-area", "sweep", "diagnose", "compare", "make-area"):
        assert f"  {name} " in r.stdout
    assert "make-samples" in r.stdout


@pytest.mark.parametrize("name", list(COMMANDS))
def test_every_subcommand_has_help(capsys, name):
    """In-process: the dispatcher the entry point calls."""
    assert main([name, "--help"]) == 0
    assert capsys.readouterr().out.startswith(f"usage: dipm {name} ")


def test_unknown_command_is_one_line(capsys):
    assert main(["run_area", "tomisato"]) == 2
    assert capsys.readouterr().err.strip().splitlines() == [
        "dipm: error: unknown command 'run_area' (did you mean 'run-area'?); "
        "commands: run-area, sweep, diagnose, compare, make-area, make-samples"
    ]


def test_bad_area_names_the_command(tmp_path):
    r = dipm("run-area", "no_such_area", "--quiet", cwd=tmp_path)
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("dipm run-area: error: no_such_area")
    assert "mtsthelens_2021" in lines[0] and "tomisato" in lines[0]  # shipped ones
    assert list(tmp_path.iterdir()) == []


def test_shipped_sample_by_name_from_another_folder(tmp_path):
    """A short run of the shipped mtsthelens_2021 (5 s simulated), named only."""
    r = dipm(
        "run-area",
        "mtsthelens_2021",
        "--max-time",
        "5",
        "--tracks",
        "none",
        "--quiet",
        cwd=tmp_path,
    )
    assert r.returncode == 0, r.stderr
    out = tmp_path / "outputs" / "mtsthelens_2021"
    s = json.loads((out / "scores.json").read_text())
    assert s["area"] == "mtsthelens_2021" and "hss" in s
    m = json.loads((out / "manifest.json").read_text())
    assert Path(m["area_path"]).name == "mtsthelens_2021"


def test_script_and_command_say_the_same(tmp_path):
    """pipelines/run_area.py and dipm run-area: the same options."""
    script = subprocess.run(
        [sys.executable, str(ROOT / "pipelines" / "run_area.py"), "--help"],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        timeout=120,
    )
    command = dipm("run-area", "--help", cwd=tmp_path, timeout=120)
    assert script.returncode == command.returncode == 0
    strip = [
        r.stdout.replace("run_area.py", "PROG").replace("dipm run-area", "PROG")
        for r in (script, command)
    ]
    # argparse wraps the usage by the width of the program name: compare words
    assert strip[0].split() == strip[1].split()
