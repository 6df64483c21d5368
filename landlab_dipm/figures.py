"""A figure of its own canvas (no pyplot, no global state), saved atomically."""

import os
import secrets
from pathlib import Path

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

__all__ = []


def _new_figure(figsize):
    fig = Figure(figsize=figsize, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def save_figure(fig, path, dpi=150):
    """Save ``fig`` to ``path`` through a temporary file in the same folder."""
    path = Path(path)
    folder = path.parent
    if not folder.is_dir():
        raise ValueError(f"output folder {str(folder)!r} does not exist")
    fmt = path.suffix.lstrip(".").lower() or "png"
    # a name of our own opened with "x" (not mkstemp): the file gets the
    # permissions of the umask, like any other output
    tmp = folder / f".{path.name}.{os.getpid()}.{secrets.token_hex(6)}.tmp"
    try:
        with open(tmp, "xb") as fh:
            fig.savefig(fh, format=fmt, dpi=dpi)
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return fig
