"""Output folders: replaced only when nothing of the user's is in them."""

import json
import os

import pytest

from landlab_dipm.io import OutputFolder
from landlab_dipm.io.errors import AreaError
from landlab_dipm.io.outdir import check_output_dir


def _fill(folder):
    with OutputFolder(folder, kind="test") as work:
        (work / "a.txt").write_text("new")


def test_new_and_empty_folders_are_accepted(tmp_path):
    check_output_dir(tmp_path / "new" / "deeper")
    (tmp_path / "empty").mkdir()
    _fill(tmp_path / "empty")
    assert (tmp_path / "empty" / "a.txt").read_text() == "new"


def test_a_folder_of_user_files_is_refused_and_kept(tmp_path):
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "notes.txt").write_text("keep")
    with pytest.raises(AreaError, match="notes.txt.*not replaced.*--force"):
        _fill(mine)
    assert (mine / "notes.txt").read_text() == "keep"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["mine"]


def test_force_replaces_a_user_folder(tmp_path):
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "notes.txt").write_text("keep")
    with OutputFolder(mine, force=True) as work:
        (work / "a.txt").write_text("new")
    assert sorted(p.name for p in mine.iterdir()) == ["a.txt", "manifest.json"]


def test_a_previous_output_is_replaced(tmp_path):
    out = tmp_path / "out"
    _fill(out)
    marker = json.loads((out / "manifest.json").read_text())
    assert marker["tool"] == "landlab-dipm" and "a.txt" in marker["files"]
    with OutputFolder(out) as work:
        (work / "b.txt").write_text("second")
    assert sorted(p.name for p in out.iterdir()) == ["b.txt", "manifest.json"]


def test_a_file_added_to_a_previous_output_is_refused(tmp_path):
    out = tmp_path / "out"
    _fill(out)
    (out / "notes.txt").write_text("mine")
    with pytest.raises(AreaError, match="previous output and files.*notes.txt"):
        _fill(out)
    assert (out / "notes.txt").read_text() == "mine"


def test_subfolders_of_a_previous_output_are_carried_over(tmp_path):
    out = tmp_path / "out"
    _fill(out)
    (out / "sweep").mkdir()
    (out / "sweep" / "sweep.csv").write_text("n,acc\n")
    _fill(out)
    assert (out / "sweep" / "sweep.csv").read_text() == "n,acc\n"


def test_a_legacy_run_manifest_marks_a_previous_output(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    legacy = {"manifest_version": 1, "area_path": "/x", "inputs": {}}
    (out / "manifest.json").write_text(json.dumps({**legacy, "parameters": {}}))
    (out / "map.png").write_bytes(b"png")
    _fill(out)
    assert not (out / "map.png").exists()


@pytest.mark.parametrize("force", [False, True])
def test_an_area_folder_is_never_an_output(tmp_path, force):
    area = tmp_path / "area"
    area.mkdir()
    (area / "area.toml").write_text('name = "x"\n')
    with pytest.raises(AreaError, match="area folder"):
        check_output_dir(area, force=force)
    with pytest.raises(AreaError, match="holds the area folder"):
        check_output_dir(tmp_path, force=force, areas=[area])
    assert (area / "area.toml").exists()


def test_bad_locations_are_named(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "file").write_text("x")
    with pytest.raises(AreaError, match="is a file, not a folder"):
        check_output_dir("file")
    with pytest.raises(AreaError, match="file is a file, not a folder"):
        check_output_dir("file/sub")
    with pytest.raises(AreaError, match="current folder"):
        check_output_dir(".")
    with pytest.raises(AreaError, match="file-system root"):
        check_output_dir("/")


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes in read-only folders")
def test_a_read_only_parent_is_refused(tmp_path):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    try:
        with pytest.raises(AreaError, match="not writable"):
            check_output_dir(ro / "out")
    finally:
        ro.chmod(0o755)


def test_an_unwritable_file_system_is_refused():
    with pytest.raises(AreaError, match="cannot be written"):
        check_output_dir("/proc/landlab_dipm_out")


@pytest.mark.parametrize("force", [False, True])
def test_subfolders_are_never_deleted(tmp_path, force):
    out = tmp_path / "outputs"
    (out / "diagnosis").mkdir(parents=True)
    (out / "diagnosis" / "diagnosis.md").write_text("report")
    with OutputFolder(out, force=force) as work:
        (work / "a.txt").write_text("new")
    assert (out / "diagnosis" / "diagnosis.md").read_text() == "report"
    assert (out / "a.txt").exists()


def test_a_legacy_diagnosis_folder_is_a_previous_output(tmp_path):
    out = tmp_path / "diagnosis"
    out.mkdir()
    for name in ("diagnosis.md", "diagnosis.json", "signals.png"):
        (out / name).write_text("old")
    _fill(out)
    assert sorted(p.name for p in out.iterdir()) == ["a.txt", "manifest.json"]
    (out / "a.txt").unlink()
    (out / "manifest.json").unlink()
    (out / "signals.png").write_text("not a diagnosis without diagnosis.json")
    with pytest.raises(AreaError, match="did not write"):
        _fill(out)
