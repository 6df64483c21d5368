"""Where outputs may go: checked before any work, never a user's folder.

An output folder is replaced as a whole (:class:`~.writers.OutputFolder`), so
before anything is simulated :func:`check_output_dir` makes sure that doing so
loses nothing the tool did not write:

- the path names a folder of its own (not ``/``, not ``.`` nor a folder
  holding the current one), is not a file, and its parent can
  be created and written to;
- it is never a study-area folder (one holding ``area.toml``) nor a folder
  holding the area being run, even with ``force``;
- it does not exist, is empty, or holds a previous output of this tool: its
  ``manifest.json`` says ``"tool": "landlab-dipm"`` (or is a run manifest of
  an earlier version) and every file in it is one that manifest lists.
  Anything else is refused unless ``force``.

Sub-folders are never deleted: those of the folder being replaced
(``sweep/``, ``diagnosis/``, ``cache/``) are carried over into the new output,
``force`` or not; ``force`` replaces only the files.
"""

import json
import os
import uuid
from pathlib import Path

from .errors import AreaError

__all__ = [
    "TOOL",
    "MANIFEST",
    "check_output_dir",
    "owned_files",
    "marker",
]

TOOL = "landlab-dipm"
MANIFEST = "manifest.json"
AREA_TOML = "area.toml"

#: What a run_area output folder held before manifests listed their files.
LEGACY_RUN_FILES = frozenset(
    {
        "max_flow_depth.tif",
        "max_speed.tif",
        "deposit_thickness.tif",
        "affected.tif",
        "affected.qml",
        "error_classes.tif",
        "error_classes.qml",
        "error_classes.png",
        "results.gpkg",
        "scores.json",
        "map.png",
        "manifest.json",
    }
)


#: What diagnosis and comparison folders held before they had a manifest,
#: by the file that marks each.
LEGACY_REPORT_FILES = {
    "diagnosis.json": frozenset(
        {
            "diagnosis.md",
            "diagnosis.json",
            "error_map.png",
            "signals.png",
            "candidates.png",
            "patches.gpkg",
        }
    ),
    "comparison.json": frozenset(
        {
            "comparison.md",
            "comparison.json",
            "ladder.png",
            "error_maps.png",
            "per_failure.png",
        }
    ),
}


def marker(kind, files, **extra):
    """The ``manifest.json`` content that marks a folder as this tool's output.

    Examples
    --------
    >>> m = marker("diagnosis", ["diagnosis.md"])
    >>> m["tool"], m["kind"], m["files"]
    ('landlab-dipm', 'diagnosis', ['diagnosis.md', 'manifest.json'])
    """
    names = sorted({*map(str, files), MANIFEST})
    return {"tool": TOOL, "kind": kind, "files": names, **extra}


def owned_files(folder):
    """The files of ``folder`` a previous output of this tool wrote, or None.

    ``None`` when the folder holds no manifest of this tool. A manifest
    without a ``files`` list (a run of an earlier version) owns the files a
    run writes; a folder without a manifest but with ``diagnosis.json`` or
    ``comparison.json`` (a report of an earlier version) the files a report
    writes.
    """
    path = Path(folder) / MANIFEST
    try:
        m = json.loads(path.read_text())
    except (OSError, ValueError):
        for sign, files in LEGACY_REPORT_FILES.items():
            if (Path(folder) / sign).is_file():
                return set(files)
        return None
    if not isinstance(m, dict):
        return None
    if m.get("tool") == TOOL and isinstance(m.get("files"), list):
        return {str(f) for f in m["files"]} | {MANIFEST}
    legacy = {"manifest_version", "area_path", "inputs", "parameters"} <= set(m)
    return set(LEGACY_RUN_FILES) if legacy else None


def _name(path):
    return str(path)


def _parent_writable(path, label):
    """The nearest existing ancestor of ``path`` is a folder we can write in."""
    parent = path.parent
    while not parent.exists():
        if parent == parent.parent:
            break
        parent = parent.parent
    if not parent.is_dir():
        raise AreaError(label, f"cannot be created: {parent} is a file, not a folder")
    probe = parent / f".{path.name}.{uuid.uuid4().hex[:8]}.probe"
    try:
        probe.mkdir()
    except OSError as exc:
        reason = exc.strerror or type(exc).__name__
        raise AreaError(
            label, f"cannot be written: {parent} is not writable ({reason.lower()})"
        ) from None
    probe.rmdir()


def check_output_dir(path, *, force=False, areas=(), content="output"):
    """Refuse an output folder whose replacement would lose anything.

    Parameters
    ----------
    path : path-like
        The output folder as given (``--out``).
    force : bool, optional
        Replace a non-empty folder that is not a previous output (``--force``).
        Area folders are refused even so.
    areas : sequence of path-like, optional
        The area folders the run reads: the output may neither be one nor
        hold one.
    content : {"output", "area", "files"}, optional
        ``"area"`` for writers of area folders (make_area, make_samples): then
        a folder holding ``area.toml`` is a previous output, not a refusal.
        ``"files"`` for a folder filled file by file and never replaced (a run
        cache, a sweep's folder): only its location is checked.

    Returns
    -------
    pathlib.Path
        The folder, resolved.

    Raises
    ------
    AreaError
        Naming the folder and what is wrong, in one line.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     mine = pathlib.Path(tmp) / "mine"
    ...     mine.mkdir()
    ...     _ = (mine / "notes.txt").write_text("keep")
    ...     try:
    ...         check_output_dir(mine)
    ...     except ValueError as exc:
    ...         print(str(exc).split(": ", 1)[1][:61])
    holds files this tool did not write (notes.txt): not replaced
    """
    given = Path(path)
    label = _name(given)
    if str(path).strip() == "":
        raise AreaError("--out", "is empty: name an output folder")
    final = given.resolve()
    if final == final.parent:
        raise AreaError(label, "is the file-system root: name an output folder")
    cwd = Path.cwd().resolve()
    if final == cwd or final in cwd.parents:
        raise AreaError(
            label,
            "is the current folder (or holds it): name a folder of its own, "
            "e.g. --out outputs/run1",
        )
    if final.exists() and not final.is_dir():
        raise AreaError(label, "exists and is a file, not a folder: name a folder")
    for area in areas:
        area = Path(area).resolve()
        if area == final or final in area.parents:
            raise AreaError(
                label,
                f"holds the area folder {area}: outputs never replace an area "
                "(choose another --out)",
            )
    if final.is_dir():
        if (final / AREA_TOML).exists() and content != "area":
            raise AreaError(
                label,
                "is a study-area folder (holds area.toml): outputs never go into "
                "an area folder (choose another --out)",
            )
        entries = [p for p in final.iterdir()]
        if entries and content == "area" and not force:
            if not (final / AREA_TOML).exists():
                raise AreaError(
                    label,
                    "exists, is not empty and holds no area.toml: not replaced",
                )
        files = [p for p in entries if not p.is_dir() and not _ours(p.name)]
        if files and content == "output" and not force:
            owned = owned_files(final)
            foreign = sorted(
                p.name for p in files if owned is None or p.name not in owned
            )
            if foreign:
                shown = ", ".join(foreign[:3])
                more = f" and {len(foreign) - 3} more" if len(foreign) > 3 else ""
                what = "files" if owned is None else "a previous output and files"
                raise AreaError(
                    label,
                    f"holds {what} this tool did not write ({shown}{more}): not "
                    "replaced (give a new or empty folder, move them, or --force "
                    "to replace them)",
                )
    _parent_writable(final, label)
    if final.is_dir() and not os.access(final, os.W_OK | os.X_OK):
        raise AreaError(label, "is not writable")
    return final


def _ours(name):
    """Hidden temporary files of :func:`~.writers.atomic_path`."""
    return name.startswith(".") and ".tmp" in name
