"""Command-line pieces the commands share: where the runs go, how they speak.

``sweep_area.py``, ``diagnose_area.py`` and ``compare_area.py`` send their
runs to a Dask scheduler, an embedded :func:`~landlab_dipm.study.local_cluster`
or, with ``--serial``, this process. :func:`add_cluster_options` declares the
three options once; :func:`start_client` turns them into a client.

Every pipeline speaks to a person in one line per warning or error
(``run_area.py: warning: failures.gpkg: ...``): :func:`one_line_warnings`
and :func:`print_error`, with the full trace behind ``--verbose``
(:func:`add_output_options` declares it with ``--force``).
"""

import argparse
import sys
import traceback
import warnings
from contextlib import contextmanager

__all__ = [
    "add_cluster_options",
    "add_output_options",
    "start_client",
    "error_line",
    "print_error",
    "one_line_warnings",
]


def add_output_options(ap, *, force=True):
    """Add ``--force`` (replace a folder of someone else's files) and ``--verbose``.

    Without ``force`` only ``--verbose`` (for a pipeline whose folders are
    filled file by file and never replaced, such as a sweep).

    Examples
    --------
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


def add_cluster_options(ap):
    """Add ``--scheduler ADDRESS | --serial`` and ``--workers N`` to ``ap``.

    Examples
    --------
    >>> import argparse
    >>> ap = argparse.ArgumentParser()
    >>> add_cluster_options(ap)
    >>> args = ap.parse_args(["--workers", "3"])
    >>> args.serial, args.scheduler, args.workers
    (False, None, 3)

    ``--workers 0`` and ``--serial --scheduler ...`` are usage errors.
    """
    where = ap.add_mutually_exclusive_group()
    where.add_argument(
        "--scheduler", metavar="ADDRESS", help="dask scheduler, e.g. tcp://host:8786"
    )
    where.add_argument(
        "--serial", action="store_true", help="run in this process, one after another"
    )
    ap.add_argument(
        "--workers",
        type=_at_least_one,
        default=None,
        metavar="N",
        help="worker processes of the local cluster (default: the cores)",
    )


def start_client(args, stack):
    """The ``distributed.Client`` the options name (None with ``--serial``).

    The client, and the local cluster when one is started, are entered into
    the ``contextlib.ExitStack`` ``stack`` and close with it.
    """
    if args.serial:
        return None
    from distributed import Client

    from ..study import local_cluster

    if args.scheduler:
        return stack.enter_context(Client(args.scheduler))
    cluster = stack.enter_context(local_cluster(args.workers))
    return stack.enter_context(Client(cluster))


def _at_least_one(text):
    value = int(text)
    if value < 1:
        raise argparse.ArgumentTypeError("must be at least 1")
    return value
