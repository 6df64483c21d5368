"""The ``dipm`` command line: one module per subcommand, and shared options.

``dipm run-area``, ``dipm sweep``, ``dipm diagnose``, ``dipm compare``,
``dipm make-area`` and ``dipm make-samples`` (:mod:`landlab_dipm.cli.main`)
call the ``main`` of :mod:`.run_area`, :mod:`.sweep`, :mod:`.diagnose`,
:mod:`.compare`, :mod:`.make_area` and :mod:`.make_samples`; the scripts
``pipelines/*.py`` call the same functions, so both spellings take the same
arguments and do the same thing. :func:`add_cluster_options` and
:func:`start_client` (:mod:`.cluster`) are the options the Dask-backed
commands share; :func:`add_output_options`, :func:`one_line_warnings` and
:func:`print_error` (:mod:`.messages`) how every command speaks (one line per
warning or error, the trace behind ``--verbose``).
"""

from .cluster import add_cluster_options, start_client
from .messages import add_output_options, error_line, one_line_warnings, print_error

__all__ = [
    "add_cluster_options",
    "add_output_options",
    "error_line",
    "one_line_warnings",
    "print_error",
    "start_client",
]
