"""Sweep Manning's n and i_cr (and effect parameters) over one or more areas.

    python pipelines/sweep_area.py tomisato
    python pipelines/sweep_area.py tomisato horonai --manning-n 0.03:0.3:8 \\
        --critical-angle 2:12:6 --scheduler tcp://10.0.0.5:8786
    python pipelines/sweep_area.py horonai --effect water_uptake \\
        --effect-param water_uptake.reduction=0:0.8:5 --search

Ranges are lo:hi:count (count values, linear, both ends included) or a comma
list. Runs go to an embedded dask LocalCluster (one single-threaded worker
process per core) unless --scheduler names a running one or --serial is given.
Every run is cached under <out>/<area>/cache/, so an interrupted sweep resumes
and a repeated one runs nothing new. Per area, <out>/<area>/ (default
outputs/<area>/sweep/) gets sweep.csv, sweep.png (accuracy heat map, best
starred) and calibration.json (best point, near-best ranges); with several
areas, joint/ gets the same for the mean accuracy.
"""

import argparse
import re
import sys
import time
from contextlib import ExitStack
from pathlib import Path

from tqdm import tqdm

ROOT = Path(__file__).resolve().parents[1]
PROG = "sweep_area.py"


RANGE_OPTIONS = ("--manning-n", "--critical-angle", "--k0", "--effect-param")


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


def parse_args(argv):
    ap = _Parser(
        prog=PROG,
        description=__doc__.split("\n\n")[0],
        epilog=__doc__.split("\n\n", 1)[1],
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    ap.add_argument(
        "areas", nargs="+", metavar="AREA", help="name under data_samples/ or folder"
    )
    ap.add_argument(
        "--manning-n",
        default="0.03:0.3:8",
        metavar="RANGE",
        help="Manning's n values (default 0.03:0.3:8)",
    )
    ap.add_argument(
        "--critical-angle",
        default="2:12:6",
        metavar="RANGE",
        help="critical deposition angle i_cr values, degrees (default 2:12:6)",
    )
    ap.add_argument(
        "--k0",
        default=None,
        metavar="RANGE",
        help="static earth pressure K0 values, e.g. 0.3:0.7:3 (default: not "
        "swept, 0.5 or area.toml [dipm])",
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
    from landlab_dipm.cli import add_cluster_options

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
        "--allow-outside",
        action="store_true",
        help="let area.toml name files outside the area folder",
    )
    ap.add_argument("--quiet", action="store_true", help="no progress bar")
    from landlab_dipm.cli import add_output_options

    add_output_options(ap, force=False)
    args = ap.parse_args(_glue_negative(sys.argv[1:] if argv is None else argv))
    if args.threads is not None and args.threads < 1:
        ap.error("--threads must be at least 1")
    if not args.margin >= 0:
        ap.error("--margin must be >= 0")
    return args


def effect_ranges(items):
    out = {}
    for item in items:
        name, sep, text = item.partition("=")
        if not sep or not name.strip():
            raise ValueError(f"--effect-param {item!r} is not NAME.PARAM=RANGE")
        out[name.strip()] = text
    return out


def main(argv=None):
    args = parse_args(argv)
    from landlab_dipm.cli import one_line_warnings

    with one_line_warnings(PROG, verbose=args.verbose):
        return _main(args)


def _main(args):
    from landlab_dipm.cli import print_error, start_client
    from landlab_dipm.study import ParameterGrid, Sweep, study_area

    try:
        ranges = {
            "manning_n": args.manning_n,
            "critical_angle_deg": args.critical_angle,
        }
        if args.k0 is not None:
            ranges["k0"] = args.k0
        grid = ParameterGrid.from_ranges(
            ranges,
            effects=args.effect,
            effect_params=effect_ranges(args.effect_param),
        )
        areas = [
            study_area(
                a, samples_dir=ROOT / "data_samples", allow_outside=args.allow_outside
            )
            for a in args.areas
        ]
        sweep = Sweep(areas, grid, out_dir=args.out, threads=args.threads)
    except (ValueError, TypeError, OSError) as exc:
        print_error(PROG, exc, verbose=args.verbose)
        return 2

    def progress(it, total):
        return tqdm(it, total=total, unit="run", desc="sweep", disable=args.quiet)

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
                f"{PROG}: interrupted after {sweep.ran} new runs; run again to resume",
                file=sys.stderr,
            )
            return 130
        except (ValueError, TypeError, OSError) as exc:
            print_error(PROG, exc, verbose=args.verbose)
            return 1
        except Exception as exc:
            if type(exc).__name__ != "KilledWorker":
                raise
            print(f"{PROG}: error: {exc} (see --scheduler logs)", file=sys.stderr)
            return 1
    elapsed = time.perf_counter() - t0
    try:
        cals = sweep.write(args.margin, search_counts=counts)
    except (ValueError, TypeError, OSError) as exc:
        print_error(PROG, exc, verbose=args.verbose)
        return 1
    where = "serially" if args.serial else (args.scheduler or "on the local cluster")
    if not sweep.ran:
        where = "nothing new to run"
    print(f"{sweep.cached} cached, {sweep.ran} run ({where}, {elapsed:.1f} s)")
    for name, cal in cals.items():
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
        moving = cal["not_at_rest"]["count"]
        if moving:
            print(
                f"  {moving} run{'s' if moving > 1 else ''} still moving at max_time: "
                "not counted as best or near-best (see sweep.csv, column counted)"
            )
        if cal.get("unbracketed"):
            print(
                "  optimum NOT bracketed: best on the grid's "
                + ", ".join(
                    f"{side} {n} edge" for n, side in cal["unbracketed"].items()
                )
                + "; extend the range there"
            )
        print(f"  {sweep.folder(name)}/")
    return 0


if __name__ == "__main__":
    sys.exit(main())
