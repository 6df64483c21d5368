"""Every pipeline checks its output folder before any run, in one line."""

import importlib.util
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def cli(name):
    sys.path.insert(0, str(ROOT / "pipelines"))
    spec = importlib.util.spec_from_file_location(
        f"_{name}", ROOT / "pipelines" / f"{name}.py"
    )
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _mine(tmp_path):
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "notes.txt").write_text("keep")
    return mine


CALLS = {
    "diagnose_area": lambda area, out: [str(area), "--out", str(out), "--serial"],
    "compare_area": lambda area, out: [
        str(area),
        "--effect",
        "bed_entrainment",
        "--out",
        str(out),
        "--serial",
    ],
}


@pytest.mark.parametrize("name", sorted(CALLS))
def test_a_folder_of_user_files_is_refused_before_any_run(
    name, tiny_area, tmp_path, capsys, monkeypatch
):
    monkeypatch.chdir(tmp_path)
    mine = _mine(tmp_path)
    code = cli(name).main(CALLS[name](tiny_area, mine))
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2
    assert err == [
        f"{name}.py: error: {mine}: holds files this tool did not write "
        "(notes.txt): not replaced (give a new or empty folder, move them, or "
        "--force to replace them)"
    ]
    assert [p.name for p in mine.iterdir()] == ["notes.txt"]
    assert not (tmp_path / "outputs").exists()  # no cache started either


@pytest.mark.parametrize("name", sorted(CALLS))
def test_the_area_folder_is_refused_even_with_force(
    name, tiny_area, tmp_path, capsys, monkeypatch
):
    monkeypatch.chdir(tmp_path)
    before = sorted(p.name for p in tiny_area.iterdir())
    code = cli(name).main([*CALLS[name](tiny_area, tiny_area), "--force"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and "holds the area folder" in err[0]
    assert sorted(p.name for p in tiny_area.iterdir()) == before


def test_sweep_into_the_area_folder_is_refused(tiny_area, tmp_path, capsys):
    code = cli("sweep_area").main(
        [str(tiny_area), "--out", str(tiny_area.parent), "--serial", "--quiet"]
    )
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1
    assert err[0].startswith("sweep_area.py: error: ") and "area folder" in err[0]
    assert not (tiny_area / "cache").exists()


def test_verbose_adds_the_trace_before_the_one_line(tiny_area, tmp_path, capsys):
    mine = _mine(tmp_path)
    run = cli("run_area")
    assert run.main([str(tiny_area), "--out", str(mine), "--quiet"]) == 2
    quiet = capsys.readouterr().err.strip().splitlines()
    assert len(quiet) == 1 and quiet[0].startswith("run_area.py: error: ")
    assert run.main([str(tiny_area), "--out", str(mine), "--quiet", "--verbose"]) == 2
    loud = capsys.readouterr().err.strip().splitlines()
    assert loud[0] == "Traceback (most recent call last):"
    assert loud[-1] == quiet[0]
