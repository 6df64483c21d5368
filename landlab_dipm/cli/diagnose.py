"""Diagnose a study area: where the calibrated DIPM fails, which effect is missing.

    dipm diagnose horonai
    dipm diagnose path/to/area --out DIR --folds 5 \\
        --scheduler tcp://10.0.0.5:8786

(``python pipelines/diagnose_area.py`` takes the same arguments.)

Calibrates the baseline (n, i_cr), maps its errors, sets them against every
covariate (the area's and the DEM-derived slope, curvature, drainage area,
wetness index, distance to channel), fits every built-in effect on every
compatible covariate and scores it with cross-validation over failures.
Writes diagnosis.md, diagnosis.json, error_map.png, signals.png,
candidates.png and patches.gpkg into DIR (default outputs/<area>/diagnosis/).
Runs go to an embedded dask LocalCluster (one single-threaded worker per core)
unless --scheduler names one or --serial is given; they are cached in
outputs/<area>/cache/diagnostics/ (or --cache), shared with dipm compare.
"""

import sys
from contextlib import ExitStack
from pathlib import Path

from .common import add_allow_outside, add_parameter_options, command_parser

PROG = "diagnose_area.py"

#: Model parameters the options may hold fixed for every run (n and i_cr are
#: calibrated).
FIXED_PARAMETERS = ("k0", "affected_depth")


def _fixed_help(param):
    return param.describe().replace("; default", " of every run; default")


def add_common(ap):
    """Options shared with ``dipm compare``."""
    from .cluster import add_cluster_options

    ap.add_argument("area", help="name under data_samples/ or path to an area folder")
    ap.add_argument(
        "--out", type=Path, default=None, metavar="DIR", help="output folder"
    )
    ap.add_argument(
        "--folds",
        type=int,
        default=5,
        metavar="K",
        help="folds over failures (default 5)",
    )
    add_cluster_options(ap)
    ap.add_argument(
        "--cache",
        type=Path,
        default=None,
        metavar="DIR",
        help="run cache (default outputs/<area>/cache/diagnostics)",
    )
    add_allow_outside(ap)
    add_parameter_options(ap, FIXED_PARAMETERS, help=_fixed_help)
    ap.add_argument("--quiet", action="store_true", help="no progress bars")
    from .messages import add_output_options

    add_output_options(ap)


def fixed_parameters(args):
    """The model parameters the options hold fixed for every run."""
    named = {name: getattr(args, name) for name in FIXED_PARAMETERS}
    return {k: v for k, v in named.items() if v is not None}


def make_runner(args, stack, folder, cache):
    """``(runner, client)``: the run cache of ``folder``, on the client of
    :func:`start_client`, with a progress bar unless ``--quiet``."""
    from ..diagnostics import Runner
    from .cluster import start_client

    client = start_client(args, stack)
    runner = Runner(
        folder,
        cache,
        client=client,
        allow_outside=args.allow_outside,
        progress=not args.quiet,
        fixed=fixed_parameters(args),
    )
    return runner, client


def n_workers(client):
    """Runs done at once: the client's workers (1 without a client)."""
    if client is None:
        return 1
    return max(1, len(client.scheduler_info().get("workers", {})))


def resolve(args, what):
    """(area folder, area name, cache folder, output folder), the output folder
    checked (:func:`~landlab_dipm.io.outdir.check_output_dir`) before any run."""
    from ..io import default_samples_dir, load_config, resolve_area
    from ..io.outdir import check_output_dir

    folder = resolve_area(args.area, default_samples_dir())
    name = load_config(folder, allow_outside=args.allow_outside).name
    cache = args.cache or Path("outputs") / name / "cache" / "diagnostics"
    out = args.out or Path("outputs") / name / what
    check_output_dir(out, force=args.force, areas=[folder])
    check_output_dir(cache, areas=[folder], content="files")
    return folder, name, cache, out


def run_cli(prog, args, work):
    """``work()`` with one-line warnings and errors (exit 2), Ctrl-C exit 130."""
    from .messages import one_line_warnings, print_error

    with one_line_warnings(prog, verbose=args.verbose):
        try:
            return work()
        except (ValueError, TypeError, OSError) as exc:
            print_error(prog, exc, verbose=args.verbose)
            return 2
        except KeyboardInterrupt:
            print(
                f"{prog}: interrupted; finished runs are in the cache", file=sys.stderr
            )
            return 130


def run_study(args, what, study, write, report):
    """The work of a command that runs a study of an area: the folders
    (:func:`resolve`), ``study(folder, runner, client)`` on the runner
    (:func:`make_runner`, closed after), ``write(out, result, force=...)``,
    then ``report(name, out, result)``'s exit code."""
    folder, name, cache, out = resolve(args, what)
    with ExitStack() as stack:
        runner, client = make_runner(args, stack, folder, cache)
        result = study(folder, runner, client)
    write(out, result, force=args.force)
    return report(name, out, result)


def main(argv=None, prog=PROG):
    """Run the command; returns the exit code."""
    ap = command_parser(prog, __doc__)
    add_common(ap)
    ap.add_argument(
        "--minutes",
        type=float,
        default=8.5,
        help="time budget (default 8.5): the screen is bought point by point "
        "and the candidates' local searches run while they fit, the promising "
        "first, then every other, then with n free; every candidate is "
        "screened at one point at least, diagnosis.md's Budget table says how "
        "the time went, and the report takes some seconds more",
    )
    args = ap.parse_args(argv)
    if args.folds < 2:
        ap.error("--folds must be at least 2")
    from ..diagnostics import diagnose, write_diagnosis

    def study(folder, runner, client):
        return diagnose(
            folder,
            runner,
            folds=args.folds,
            minutes=args.minutes,
            workers=n_workers(client),
            allow_outside=args.allow_outside,
        )

    return run_cli(
        prog, args, lambda: run_study(args, "diagnosis", study, write_diagnosis, report)
    )


def report(name, out, diag):
    """Print the diagnosis's summary; exit code 0."""
    d = diag.as_dict()
    b = d["baseline"]
    print(
        f"area {name}: calibrated baseline n = {b['parameters']['manning_n']:g}, "
        f"i_cr = {b['parameters']['critical_angle_deg']:g} deg, accuracy "
        f"{b['accuracy_index']:.1f} %"
    )
    for c in d["candidates"][:5]:
        gain = c.get("cv_gain")
        print(
            f"  {c['label']:<40} cv gain "
            f"{'n/a' if gain is None else f'{gain:+.1f}'}"
            f"{'  significant' if c['significant'] else ''}"
        )
    print(f"verdict: {d['verdict']['text']}")
    print(
        f"{d['runs']} runs ({d['runs_computed']} computed, {d['runs_from_cache']} "
        f"cached), {d['seconds'] / 60:.1f} min; report in {out}/diagnosis.md"
    )
    return 0
