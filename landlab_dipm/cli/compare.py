"""Add an effect and watch the error fall: baseline against extended model.

    dipm compare horonai \\
        --effect water_uptake:covariate=wetness,threshold=0.58,reduction=0.65
    dipm compare horonai --effect mymodule:MyEffect:k=2 --out DIR

(``python pipelines/compare_area.py`` takes the same arguments.)

Calibrates the baseline and the baseline plus the effect(s) the same way (the
same search over the same (n, i_cr) grid, effect parameters as given) and
writes comparison.md, comparison.json, ladder.png, error_maps.png and
per_failure.png into DIR (default outputs/<area>/comparison/). A class of your
own is named module:Class[:param=value,...] (an importable module, or
module.py in the current folder) or path/to/file.py:Class[:...]; the Dask
workers import it the same way (run from the folder that holds it, or --serial).
Runs are cached with dipm diagnose's, so the baseline is not run again.
"""

from .common import command_parser
from .diagnose import add_common, run_cli, run_study

PROG = "compare_area.py"


def main(argv=None, prog=PROG):
    """Run the command; returns the exit code."""
    ap = command_parser(prog, __doc__)
    add_common(ap)
    ap.add_argument(
        "--effect",
        action="append",
        required=True,
        metavar="SPEC",
        help="effect to add, NAME[:param=value,...], module:Class[:...] or "
        "file.py:Class[:...] (repeatable)",
    )
    args = ap.parse_args(argv)
    if args.folds < 2:
        ap.error("--folds must be at least 2")
    from ..diagnostics import compare, write_comparison
    from ..effects.registry import make_effect

    def work():
        effects = [make_effect(spec) for spec in args.effect]

        def study(folder, runner, client):
            return compare(
                folder,
                effects,
                runner,
                folds=args.folds,
                allow_outside=args.allow_outside,
            )

        return run_study(args, "comparison", study, write_comparison, report)

    return run_cli(prog, args, work)


def report(name, out, comp):
    """Print the comparison's summary; exit code 0."""
    d = comp.as_dict()
    b, e = d["baseline"], d["extended"]
    print(
        f"area {name}: baseline {b['accuracy_index']:.1f} % (n = "
        f"{b['parameters']['manning_n']:g}, i_cr = "
        f"{b['parameters']['critical_angle_deg']:g} deg) -> extended "
        f"{e['accuracy_index']:.1f} % (n = {e['parameters']['manning_n']:g}, "
        f"i_cr = {e['parameters']['critical_angle_deg']:g} deg): "
        f"{d['gain']:+.1f} points"
    )
    cv = d["cross_validation"]
    if cv:
        print(
            f"cross-validated over failures: {cv['cv_gain']:+.1f} points "
            f"({'significant' if cv['significant'] else 'not significant'})"
        )
    print(
        f"{d['runs']} runs, {d['seconds'] / 60:.1f} min; report in {out}/comparison.md"
    )
    return 0
