"""Regenerate the shipped SYNTHETIC sample areas data_samples/tomisato and horonai.

    dipm make-samples               # both, into the shipped data_samples/
    dipm make-samples horonai --out /tmp/samples

(``python pipelines/make_samples.py`` takes the same arguments.)

The real GSI 10 m DEM and slope-failure maps of Tomisato and Horonai (Atsuma,
Hokkaido, 2018) cannot be fetched here; these folders are procedural stand-ins
(landlab_dipm.synthetic.make_area): hills and valley-floor fields of the same
size and cell size, placed in JGD2011 / Japan Plane Rectangular CS XII near
Atsuma, with an observed affected area from a truth run whose physics the
baseline DIPM lacks. Which physics is written only in each folder's truth.json.
"""

import sys
import time
from pathlib import Path

from .common import command_parser

PROG = "make_samples.py"

#: The samples: make_area arguments (the hidden effects included).
SAMPLES = {
    "tomisato": {
        "shape": (200, 200),
        "dx": 10.0,
        "seed": 2018,
        "kind": "hills",
        "n_failures": 40,
        "xy_of_lower_left": (-27000.0, -134000.0),
        # Vegetation: forest is rougher (paper: "n increases with the
        # vegetation density").
        "hidden_effects": [
            "landcover_roughness:covariate=landcover,classes=1,factor=3"
        ],
        "place": "Tomisato, Atsuma (2 km x 2 km)",
        "description": (
            "SYNTHETIC stand-in for the Tomisato district, Atsuma, Hokkaido "
            "(2018 Hokkaido Eastern Iburi earthquake): procedural ash-covered "
            "hills around valley-floor fields, 2 km x 2 km at 10 m, shallow slope "
            "failures and covariates. Not real data; see README.md."
        ),
    },
    "horonai": {
        "shape": (300, 300),
        "dx": 10.0,
        "seed": 906,
        "kind": "valley",
        "river": True,
        "n_failures": 50,
        "xy_of_lower_left": (-22500.0, -139000.0),
        # Flows that reach the wet ground by the river take up water and lose
        # yield strength (paper: the lower i_cr of the Hidaka-Horonai river
        # blockage area).
        "hidden_effects": [
            "water_uptake:covariate=wetness,threshold=0.6,rate=0.2,reduction=0.6"
        ],
        "place": "Horonai, Atsuma, with the Hidaka-Horonai river (3 km x 3 km)",
        "description": (
            "SYNTHETIC stand-in for the Horonai district, Atsuma, Hokkaido, and "
            "the Hidaka-Horonai river (2018 Hokkaido Eastern Iburi earthquake): "
            "a procedural river valley between ash-covered hills, 3 km x 3 km at "
            "10 m, shallow slope failures and covariates. Not real data; see "
            "README.md."
        ),
    },
}


def parse_args(argv, prog=PROG):
    from ..io import default_samples_dir

    ap = command_parser(prog, __doc__)
    ap.add_argument(
        "names",
        nargs="*",
        metavar="NAME",
        help=f"samples to make ({', '.join(SAMPLES)}; default all)",
    )
    ap.add_argument(
        "--out",
        type=Path,
        default=default_samples_dir(),
        help="folder to write the samples into (default: the shipped "
        "data_samples/, landlab_dipm/data_samples)",
    )
    args = ap.parse_args(argv)
    unknown = [n for n in args.names if n not in SAMPLES]
    if unknown:
        ap.error(f"unknown sample(s) {', '.join(unknown)}; known: {', '.join(SAMPLES)}")
    return args


def main(argv=None, prog=PROG, command="python pipelines/make_samples.py"):
    """Run the command; returns the exit code."""
    args = parse_args(argv, prog)
    from ..synthetic import make_area, read_truth

    names = args.names or list(SAMPLES)
    for name in names:
        spec = dict(SAMPLES[name])
        command_line = f"{command} {name}"
        t0 = time.perf_counter()
        try:
            folder = make_area(args.out / name, name=name, command=command_line, **spec)
        except (ValueError, TypeError, OSError) as exc:
            print(f"{prog}: error: {name}: {exc}", file=sys.stderr)
            return 1
        truth = read_truth(folder)
        size = sum(f.stat().st_size for f in folder.rglob("*") if f.is_file())
        print(
            f"{folder}/: {truth['n_failures']} failures, "
            f"{truth['observed_cells']} observed cells, "
            f"{size / 1e6:.2f} MB, {time.perf_counter() - t0:.0f} s"
        )
    return 0
