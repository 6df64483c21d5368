"""Run the DIPM on one study area end to end.

    dipm run-area tomisato
    dipm run-area path/to/area --manning-n 0.08 --critical-angle-deg 7

(``python pipelines/run_area.py`` takes the same arguments.)

Loads the area (a name under data_samples/ or a folder in the study-area
format), seeds soil columns from its failure polygons, runs until the flow
rests, writes GeoTIFFs, a GeoPackage, scores.json and map.png into
outputs/<area>/, and prints the confusion matrix and accuracy index.
"""

import sys
from pathlib import Path

from tqdm import tqdm

from .common import add_allow_outside, add_parameter_options, command_parser

PROG = "run_area.py"

#: The model parameters with a flag (``--manning-n`` ...).
RUN_PARAMETERS = (
    "manning_n",
    "critical_angle_deg",
    "k0",
    "affected_depth",
    "spacing",
    "max_time",
)


def parse_args(argv, prog=PROG):
    ap = command_parser(prog, __doc__, epilog=False)
    ap.add_argument(
        "area", nargs="?", help="name under data_samples/ or path to an area folder"
    )
    ap.add_argument(
        "--reproduce",
        type=Path,
        metavar="MANIFEST",
        help="re-run the run of outputs/X/manifest.json and check the "
        "rasters come out bit-identical",
    )
    add_parameter_options(ap, RUN_PARAMETERS)
    ap.add_argument(
        "--effect",
        action="append",
        default=[],
        metavar="SPEC",
        help="add an effect NAME[:param=value,...] or module:Class (repeatable)",
    )
    ap.add_argument(
        "--out", type=Path, default=None, help="output folder (default outputs/<area>)"
    )
    add_allow_outside(ap)
    ap.add_argument(
        "--tracks",
        choices=("all", "decimated", "none"),
        default="decimated",
        help="particle tracks in results.gpkg: every recorded vertex, a bounded "
        "number (default: at most 1000 tracks and 50,000 vertices), or none",
    )
    ap.add_argument("--quiet", action="store_true", help="no progress bar")
    from .messages import add_output_options

    add_output_options(ap)
    args = ap.parse_args(argv)
    if (args.area is None) == (args.reproduce is None):
        ap.error("give an AREA or --reproduce MANIFEST (not both)")
    return args


def main(argv=None, prog=PROG):
    """Run the command; returns the exit code."""
    args = parse_args(argv, prog)
    from .messages import one_line_warnings

    with one_line_warnings(prog, verbose=args.verbose):
        return _main(args, prog)


def _main(args, prog):
    from ..balance import balance_line
    from ..workflow import reproduce, run_area
    from .messages import print_error

    bar = None

    def progress(dipm):
        nonlocal bar
        if args.quiet:
            return
        if bar is None:
            bar = tqdm(
                total=round(dipm.parameters["max_time"]),
                unit="s sim",
                desc="DIPM",
                leave=False,
            )
        bar.n = min(round(dipm.time), bar.total)
        moving = int((abs(dipm.particles.vx) + abs(dipm.particles.vy) > 0).sum())
        bar.set_postfix(moving=moving, refresh=False)
        bar.refresh()

    identical = None
    try:
        if args.reproduce is not None:
            res, identical = reproduce(
                args.reproduce, out_dir=args.out, progress=progress, force=args.force
            )
        else:
            effects = []
            if args.effect:
                from ..effects.registry import make_effect

                effects = [make_effect(spec) for spec in args.effect]
            res = run_area(
                args.area,
                out_dir=args.out,
                effects=effects,
                progress=progress,
                allow_outside=args.allow_outside,
                force=args.force,
                tracks=args.tracks,
                **{name: getattr(args, name) for name in RUN_PARAMETERS},
            )
    except (ValueError, TypeError, OSError) as exc:
        print_error(prog, exc, verbose=args.verbose)
        return 2
    except KeyboardInterrupt:
        print(
            f"{prog}: interrupted; previous outputs left as they were",
            file=sys.stderr,
        )
        return 130
    finally:
        if bar is not None:
            bar.close()
    dipm, s, t = res.component, res.summary, res.timings
    p, mb = res.parameters, res.mass_balance
    print(
        f"area {res.area.name}: n = {p['manning_n']:g}, "
        f"i_cr = {p['critical_angle_deg']:g} deg, K0 = {p['k0']:g}, "
        f"d0 = {p['spacing']:g} m, "
        f"{mb['n_columns']} columns, "
        f"{res.area.failures.shape[0]} failures"
    )
    print(
        f"flow {'rested' if dipm.at_rest else 'still moving'} after "
        f"{dipm.time:.0f} s simulated ({dipm.n_steps} steps); "
        f"outflow {mb['outflow_m3']:.0f} m3"
    )
    print(balance_line(mb))
    if s is not None:
        c = s["confusion"]
        print(f"{'':10}{'observed':>10}{'not obs.':>10}")
        print(f"{'simulated':10}{c['tp']:>10}{c['fp']:>10}")
        print(f"{'not sim.':10}{c['fn']:>10}{c['tn']:>10}")
        print(
            f"accuracy index TP/(TP+FP+FN) = {s['accuracy_index']:.1f} %   "
            f"(precision {s['precision']:.2f}, recall {s['recall']:.2f}, "
            f"kappa {s['kappa']:.2f})"
        )
        print("as r.avaflow reports it: " + _peer_scores(s))
    else:
        print("no observed area in area.toml: nothing to score")
    print("time: " + ", ".join(f"{k[:-2]} {v:.1f} s" for k, v in t.items()))
    print(f"outputs in {res.out_dir}/")
    if identical is not None:
        same = all(identical.values()) and bool(identical)
        for name, ok in sorted(identical.items()):
            print(f"  {name}: {'bit-identical' if ok else 'DIFFERS'}")
        print(
            "reproduced: " + ("all rasters bit-identical" if same else "rasters differ")
        )
        return 0 if same else 1
    return 0


def _peer_scores(s):
    """``CSI 0.74, HSS 0.83, D2PC 0.16, FoC 0.98`` (``n/a`` where undefined)."""
    names = {"csi": "CSI", "hss": "HSS", "d2pc": "D2PC", "foc": "FoC"}
    return ", ".join(
        f"{label} {'n/a' if s.get(key) is None else format(s[key], '.2f')}"
        for key, label in names.items()
    )
