"""Files written atomically (:func:`atomic_path`) and colours parsed once.

A file is written to a hidden temporary file in its folder and moved into
place with ``os.replace``; nothing is left half-written under its final name.
Shared by :mod:`.writers` and :mod:`.styles` (both re-export these names).
"""

import os
import re
import uuid
from contextlib import contextmanager
from pathlib import Path

__all__ = ["atomic_path", "parse_color"]

_SIDECARS = (".aux.xml",)


def _token():
    return uuid.uuid4().hex[:8]


def _remove(path):
    path = Path(path)
    for p in [path] + [Path(f"{path}{s}") for s in _SIDECARS]:
        try:
            p.unlink()
        except FileNotFoundError:
            pass


@contextmanager
def atomic_path(final_path):
    """Yield a temporary path to write to; move it to ``final_path`` on success.

    The temporary file sits in the same folder (so ``os.replace`` is atomic),
    is hidden (``.`` first) and keeps the suffix (so GDAL picks its driver):
    ``out/.depth.tif.1a2b3c4d.tmp.tif``. On any exception, ``KeyboardInterrupt``
    included, it is removed and ``final_path`` is left as it was. The parent
    folder is created if needed.

    Parameters
    ----------
    final_path : path-like

    Yields
    ------
    pathlib.Path

    Examples
    --------
    >>> import tempfile, pathlib
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     final = pathlib.Path(tmp) / "note.txt"
    ...     with atomic_path(final) as part:
    ...         _ = part.write_text("done")
    ...         hidden = part.name.startswith(".") and part.name.endswith(".tmp.txt")
    ...     names = sorted(p.name for p in final.parent.iterdir())
    ...     print(hidden, final.read_text(), names)
    True done ['note.txt']
    """
    final = Path(final_path)
    final.parent.mkdir(parents=True, exist_ok=True)
    tmp = final.with_name(f".{final.name}.{_token()}.tmp{final.suffix}")
    try:
        yield tmp
        if not tmp.exists():
            raise FileNotFoundError(f"{final}: nothing was written to {tmp.name}")
        os.replace(tmp, final)
        for suffix in _SIDECARS:
            side = Path(f"{tmp}{suffix}")
            if side.exists():
                os.replace(side, Path(f"{final}{suffix}"))
    except BaseException:
        _remove(tmp)
        raise


def parse_color(color):
    """An ``(r, g, b, a)`` tuple from ``"#rrggbb"``, ``"#rrggbbaa"`` or a tuple.

    Examples
    --------
    >>> parse_color("#1b9e77"), parse_color((10, 20, 30))
    ((27, 158, 119, 255), (10, 20, 30, 255))
    """
    if isinstance(color, str):
        if not re.fullmatch(r"#[0-9a-fA-F]{6}([0-9a-fA-F]{2})?", color):
            raise ValueError(f"colour must be '#rrggbb', got {color!r}")
        rgba = [int(color[i : i + 2], 16) for i in range(1, len(color), 2)]
    else:
        rgba = [int(c) for c in color]
    if len(rgba) == 3:
        rgba.append(255)
    if len(rgba) != 4 or not all(0 <= c <= 255 for c in rgba):
        raise ValueError(f"colour must be 3 or 4 values in 0..255, got {color!r}")
    return tuple(rgba)
