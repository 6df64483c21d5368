"""How every command speaks: one line per warning or error.

``run_area.py: warning: failures.gpkg: ...``: :func:`one_line_warnings` and
:func:`print_error`, with the full trace behind ``--verbose``
(:func:`add_output_options` declares it with ``--force``).
"""

import sys
import traceback
import warnings
from contextlib import contextmanager

__all__ = ["add_output_options", "error_line", "print_error", "one_line_warnings"]


def add_output_options(ap, *, force=True):
    """Add ``--force`` (replace a folder of someone else's files) and ``--verbose``.

    Without ``force`` only ``--verbose`` (for a pipeline whose folders are
    filled file by file and never replaced, such as a sweep).

    Examples
    --------
    >>> import argparse
    >>> ap = argparse.ArgumentParser()
    >>> add_output_options(ap)
    >>> args = ap.parse_args(["--force"])
    >>> args.force, args.verbose
    (True, False)
    """
    if force:
        ap.add_argument(
            "--force",
            action="store_true",
            help="replace an output folder that holds files this tool did not "
            "write (an area folder is never replaced)",
        )
    ap.add_argument(
        "--verbose",
        action="store_true",
        help="print the full trace of errors and warnings",
    )


def error_line(exc):
    """One line for a person: the message of ``exc``, OS errors without errno.

    Examples
    --------
    >>> error_line(PermissionError(13, "Permission denied", "/out/x.tif"))
    '/out/x.tif: permission denied'
    >>> error_line(ValueError("dem.tif: has no CRS"))
    'dem.tif: has no CRS'
    """
    if isinstance(exc, OSError) and exc.strerror:
        where = exc.filename if exc.filename is not None else type(exc).__name__
        return f"{where}: {exc.strerror[0].lower()}{exc.strerror[1:]}"
    text = " ".join(str(exc).split())
    return text or type(exc).__name__


def print_error(prog, exc, *, verbose=False, file=None):
    """``prog: error: <one line>`` on stderr; the trace first with ``verbose``."""
    file = sys.stderr if file is None else file
    if verbose:
        traceback.print_exception(exc, file=file)
    print(f"{prog}: error: {error_line(exc)}", file=file)


@contextmanager
def one_line_warnings(prog, *, verbose=False, file=None):
    """Show warnings as ``prog: warning: <message>``, one line each.

    With ``verbose`` the source file and line follow the message. Each
    distinct message is shown once.

    Examples
    --------
    >>> import io
    >>> buf = io.StringIO()
    >>> with one_line_warnings("run_area.py", file=buf):
    ...     warnings.warn("failures.gpkg: 3 failures use default_depth_m 1.5")
    >>> buf.getvalue()
    'run_area.py: warning: failures.gpkg: 3 failures use default_depth_m 1.5\\n'
    """

    def show(message, category, filename, lineno, file_=None, line=None):
        out = sys.stderr if file is None else file
        text = " ".join(str(message).split())
        where = f" ({filename}:{lineno})" if verbose else ""
        print(f"{prog}: warning: {text}{where}", file=out)

    with warnings.catch_warnings():
        warnings.simplefilter("default")
        warnings.showwarning = show
        yield
