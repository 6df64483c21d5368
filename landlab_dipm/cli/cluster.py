"""Command-line options the Dask-backed commands share: where the runs go.

``sweep_area.py``, ``diagnose_area.py`` and ``compare_area.py`` send their
runs to a Dask scheduler, an embedded :func:`~landlab_dipm.study.local_cluster`
or, with ``--serial``, this process. :func:`add_cluster_options` declares the
three options once; :func:`start_client` turns them into a client.
"""

import argparse

__all__ = ["add_cluster_options", "start_client"]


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
