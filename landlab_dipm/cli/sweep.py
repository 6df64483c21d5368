"""Sweep Manning's n and i_cr (and effect parameters) over one or more areas.

    dipm sweep tomisato
    dipm sweep tomisato horonai --manning-n 0.03:0.3:8 \\
        --critical-angle-deg 2:12:6 --scheduler tcp://10.0.0.5:8786
    dipm sweep horonai --effect water_uptake \\
        --effect-param water_uptake.reduction=0:0.8:5 --search
    dipm sweep tomisato --search --probability --best
    dipm sweep tomisato \\
        --ensemble manning_n=0.05:0.2,critical_angle_deg=4:10 --runs 32

(``python pipelines/sweep_area.py`` takes the same arguments.)

Ranges are lo:hi:count (count values, linear, both ends included) or a comma
list. Runs go to an embedded dask LocalCluster (one single-threaded worker
process per core) unless --scheduler names a running one or --serial is given.
Every run is cached under <out>/<area>/cache/, so an interrupted sweep resumes
and a repeated one runs nothing new. Per area, <out>/<area>/ (default
outputs/<area>/sweep/) gets sweep.csv, sweep.png (accuracy heat map, best
starred) and calibration.json (best point, near-best ranges); with several
areas, joint/ gets the same for the mean accuracy.

--probability adds <out>/<area>/probability/: the fraction of the near-best
runs (within --margin of the best) that reach each cell and that deposit on
it (reach_probability.tif, deposit_probability.tif, with .qml styles) and
probability.json (the runs, AUROC against the observed area). --ensemble
runs --runs parameter sets drawn by a Latin hypercube (--seed) over the
ranges instead of a grid, in <out>/<area>/ (default outputs/<area>/ensemble/):
ensemble.csv and the probability maps of all its runs. --best writes the
best run's full output folder (as dipm run-area does) to <out>/<area>/best/.
"""

import argparse
import re
import sys
import time
from contextlib import ExitStack
from pathlib import Path

from tqdm import tqdm

from ..parameters import flag
from .common import (
    add_allow_outside,
    add_parameter_options,
    command_parser,
    parameter_flags,
)

PROG = "sweep_area.py"


#: The model parameters with a range flag (``--manning-n RANGE`` ...).
SWEPT_PARAMETERS = ("manning_n", "critical_angle_deg", "k0")
RANGE_OPTIONS = (*parameter_flags(SWEPT_PARAMETERS), "--effect-param")


def _range_help(param):
    from ..study import DEFAULT_RANGES

    head = f"{param.doc} {param.symbol} values ({param.units})"
    if param.name in DEFAULT_RANGES:
        return f"{head}; default {DEFAULT_RANGES[param.name]}"
    default = param.default_doc or f"{param.default:g}"
    return f"{head}, e.g. 0.3:0.7:3; default: not swept, {default} or area.toml [dipm]"


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        """One line, exit 2 (no usage block)."""
        self.exit(2, f"{self.prog}: error: {message}\n")


def _glue_negative(argv):
    """``--manning-n -0.1:0.2:3`` as ``--manning-n=-0.1:0.2:3`` (else argparse
    takes the range for an option and the check of the value never runs)."""
    out = list(argv)
    i = 0
    while i < len(out) - 1:
        value = out[i + 1]
        if out[i] in RANGE_OPTIONS and re.match(r"-[\d.]", value):
            out[i : i + 2] = [f"{out[i]}={value}"]
        i += 1
    return out


def parse_args(argv, prog=PROG):
    ap = command_parser(prog, __doc__, parser_class=_Parser)
    ap.add_argument(
        "areas", nargs="+", metavar="AREA", help="name under data_samples/ or folder"
    )
    add_parameter_options(
        ap, SWEPT_PARAMETERS, type=None, metavar="RANGE", help=_range_help
    )
    ap.add_argument(
        "--effect",
        action="append",
        default=[],
        metavar="SPEC",
        help="effect NAME[:param=value,...] in every run (repeatable)",
    )
    ap.add_argument(
        "--effect-param",
        action="append",
        default=[],
        metavar="NAME.PARAM=RANGE",
        help="sweep an effect parameter too, e.g. water_uptake.reduction=0:0.8:5",
    )
    from .cluster import add_cluster_options

    add_cluster_options(ap)
    ap.add_argument(
        "--threads",
        type=int,
        default=None,
        metavar="N",
        help="numba threads per run (default: 1 on a cluster, all with --serial)",
    )
    ap.add_argument(
        "--out",
        type=Path,
        default=None,
        metavar="DIR",
        help="output folder: DIR/<area>/ (default outputs/<area>/sweep/)",
    )
    ap.add_argument(
        "--margin",
        type=float,
        default=2.0,
        help="near-best: within this many accuracy points of the best (default 2)",
    )
    ap.add_argument(
        "--search",
        action="store_true",
        help="calibrate by successive refinement instead of the whole grid",
    )
    ap.add_argument(
        "--probability",
        action="store_true",
        help="probability maps of the near-best runs in <out>/<area>/probability/",
    )
    ap.add_argument(
        "--ensemble",
        metavar="NAME=LO:HI,...",
        help="a Latin-hypercube ensemble over these ranges instead of a grid "
        "(with its probability maps), e.g. manning_n=0.05:0.2,critical_angle_deg=4:10",
    )
    ap.add_argument(
        "--runs", type=int, default=None, help="runs of --ensemble (default 32)"
    )
    ap.add_argument(
        "--seed",
        type=int,
        default=None,
        help="seed of the --ensemble design (default 20)",
    )
    ap.add_argument(
        "--best",
        action="store_true",
        help="write the best run's full output folder to <out>/<area>/best/",
    )
    add_allow_outside(ap)
    ap.add_argument("--quiet", action="store_true", help="no progress bar")
    from .messages import add_output_options

    add_output_options(ap, force=False)
    args = ap.parse_args(_glue_negative(sys.argv[1:] if argv is None else argv))
    if args.threads is not None and args.threads < 1:
        ap.error("--threads must be at least 1")
    if not args.margin >= 0:
        ap.error("--margin must be >= 0")
    if args.ensemble is None:
        for option, value in (("--runs", args.runs), ("--seed", args.seed)):
            if value is not None:
                ap.error(f"{option} needs --ensemble")
    else:
        drop = [flag(n) for n in SWEPT_PARAMETERS if getattr(args, n) is not None]
        drop += ["--effect-param"] * bool(args.effect_param)
        drop += ["--search"] * args.search
        if drop:
            ap.error("--ensemble samples its own ranges: drop " + ", ".join(drop))
        args.runs = 32 if args.runs is None else args.runs
        if args.runs < 1:
            ap.error("--runs must be at least 1")
    return args


def effect_ranges(items):
    out = {}
    for item in items:
        name, sep, text = item.partition("=")
        if not sep or not name.strip():
            raise ValueError(f"--effect-param {item!r} is not NAME.PARAM=RANGE")
        out[name.strip()] = text
    return out


def _design(args):
    from ..probability import DEFAULT_SEED, EnsembleDesign
    from ..study import DEFAULT_RANGES, ParameterGrid

    if args.ensemble is not None:
        seed = DEFAULT_SEED if args.seed is None else args.seed
        return EnsembleDesign.from_ranges(
            args.ensemble, args.runs, seed=seed, effects=args.effect
        )
    ranges = {
        name: getattr(args, name) or DEFAULT_RANGES.get(name)
        for name in SWEPT_PARAMETERS
    }
    ranges = {name: text for name, text in ranges.items() if text is not None}
    return ParameterGrid.from_ranges(
        ranges, effects=args.effect, effect_params=effect_ranges(args.effect_param)
    )


def _check_targets(sweep, args):
    """Output folders that exist as files stop the command before any run."""
    names = ["probability"] * (args.probability or args.ensemble is not None)
    names += ["best"] * args.best
    for area in sweep.areas:
        for path in [sweep.folder(area.name)] + [
            sweep.folder(area.name) / n for n in names
        ]:
            if path.exists() and not path.is_dir():
                raise ValueError(f"{path}: exists and is not a folder")


def main(argv=None, prog=PROG):
    """Run the command; returns the exit code."""
    args = parse_args(argv, prog)
    from .messages import one_line_warnings

    with one_line_warnings(prog, verbose=args.verbose):
        return _main(args, prog)


def _main(args, prog):
    from ..probability import write_ensemble, write_sweep_probability
    from ..study import Sweep, study_area
    from .cluster import start_client
    from .messages import print_error

    ensemble = args.ensemble is not None
    try:
        grid = _design(args)
        areas = [study_area(a, allow_outside=args.allow_outside) for a in args.areas]
        sweep = Sweep(
            areas,
            grid,
            out_dir=args.out,
            threads=args.threads,
            masks=args.probability or ensemble,
            subfolder="ensemble" if ensemble else "sweep",
        )
        _check_targets(sweep, args)
    except (ValueError, TypeError, OSError) as exc:
        print_error(prog, exc, verbose=args.verbose)
        return 2

    def progress(it, total):
        desc = "ensemble" if ensemble else "sweep"
        return tqdm(it, total=total, unit="run", desc=desc, disable=args.quiet)

    t0 = time.perf_counter()
    counts = None
    with ExitStack() as stack:
        try:
            if args.search or sweep.missing(sweep.runs()):
                sweep.client = start_client(args, stack)
            if args.search:
                counts = sweep.search(progress=progress)
            else:
                sweep.run(progress=progress)
        except KeyboardInterrupt:
            print(
                f"{prog}: interrupted after {sweep.ran} new runs; run again to resume",
                file=sys.stderr,
            )
            return 130
        except (ValueError, TypeError, OSError) as exc:
            print_error(prog, exc, verbose=args.verbose)
            return 1
        except Exception as exc:
            if type(exc).__name__ != "KilledWorker":
                raise
            print(f"{prog}: error: {exc} (see --scheduler logs)", file=sys.stderr)
            return 1
    elapsed = time.perf_counter() - t0
    where = "serially" if args.serial else (args.scheduler or "on the local cluster")
    if not sweep.ran:
        where = "nothing new to run"
    print(f"{sweep.cached} cached, {sweep.ran} run ({where}, {elapsed:.1f} s)")
    probability = {}
    if ensemble:
        probability = write_ensemble(sweep)
        cals = {}
    else:
        if args.probability:
            probability = write_sweep_probability(sweep, args.margin)
        extra = {
            name: {"probability": _probability_entry(p)}
            for name, p in probability.items()
        }
        try:
            cals = sweep.write(args.margin, search_counts=counts, extra=extra)
        except (ValueError, TypeError, OSError) as exc:
            print_error(prog, exc, verbose=args.verbose)
            return 1
    for name, cal in cals.items():
        _print_calibration(name, cal, sweep)
    for name, p in probability.items():
        auc = (p["auroc"] or {}).get("reached")
        auc = "no observed area" if auc is None else f"AUROC {auc:.3f}"
        print(
            f"{name}: probability of {p['runs']} runs ({auc}); "
            f"reached by any {p['cells']['reached_by_any']} cells, by all "
            f"{p['cells']['reached_by_all']}"
        )
        print(f"  {sweep.folder(name) / 'probability'}/")
    if args.best:
        for area in areas:
            res = sweep.write_best(area.name)
            acc = (res.summary or {}).get("accuracy_index")
            print(f"{area.name}: best run ({acc:.1f} %) written to {res.out_dir}/")
    return 0


def _probability_entry(p):
    return {
        "folder": "probability",
        "runs": p["runs"],
        "auroc": p["auroc"],
        "set": p["set"]["method"],
    }


def _print_calibration(name, cal, sweep):
    b, r = cal["best"], cal["near_best_ranges"]
    extra = "".join(
        f", {k} = {v:.3g}"
        for k, v in b.items()
        if k not in ("manning_n", "critical_angle_deg", "accuracy_index")
    )
    runs = f"{cal['runs']} of {cal['grid_size']} points run"
    if "search" in cal:
        runs = f"search: {cal['search']['runs']} of {cal['grid_size']} points"
    print(
        f"{name}: best {b['accuracy_index']:.1f} % at n = {b['manning_n']:.3g}, "
        f"i_cr = {b['critical_angle_deg']:.3g} deg{extra} ({runs}); within "
        f"{r['margin']:g} points: n {r['manning_n'][0]:.3g}-"
        f"{r['manning_n'][1]:.3g}, i_cr {r['critical_angle_deg'][0]:.3g}-"
        f"{r['critical_angle_deg'][1]:.3g} deg"
    )
    moving = cal.get("not_at_rest", {}).get("count", 0)
    if moving:
        print(
            f"  {moving} run{'s' if moving > 1 else ''} still moving at max_time: "
            "not counted as best or near-best (see sweep.csv, column counted)"
        )
    if cal.get("unbracketed"):
        print(
            "  optimum NOT bracketed: best on the grid's "
            + ", ".join(f"{side} {n} edge" for n, side in cal["unbracketed"].items())
            + "; extend the range there"
        )
    print(f"  {sweep.folder(name)}/")
