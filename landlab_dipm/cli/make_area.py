"""Build a study-area folder (docs/area_format.md) from grids and vectors.

    dipm make-area OUT --dem dem.tif --failures slides.shp \\
        --depth-attribute depth --observed mapped.gpkg
    dipm make-area OUT --dem dem.asc --crs EPSG:32149 \\
        --source-mask source.asc --depth depth.asc --observed-dod dod.asc

(``python pipelines/make_area.py`` takes the same arguments.)

The DEM may be a GeoTIFF or an ESRI ASCII grid (.asc, with or without .prj;
--crs assigns a CRS to a DEM without one and records it as assumed). Failures
come from a polygon layer (any OGR format) or a source-mask grid (cells with
data and not 0), polygonised one polygon per 8-connected patch; a depth grid
gives each its depth_m (mean |depth|) and volume_m3. The observed affected
area comes from a polygon layer or from grids: --observed-mask and/or
--observed-dod (cells where the DoD is not 0), united with the source cells.
Grids other than the DEM and covariates must lie on the DEM's grid. The folder
is written atomically, loaded back as a check, and gets a README.md recording
this command.
"""

import sys
from pathlib import Path

from .common import command_parser

PROG = "make_area.py"


def parse_args(argv, prog=PROG):
    ap = command_parser(prog, __doc__)
    ap.add_argument("out", type=Path, help="the area folder to write")
    ap.add_argument("--dem", type=Path, required=True, help="DEM grid (m)")
    ap.add_argument(
        "--crs",
        default=None,
        help="CRS of a DEM that has none, e.g. EPSG:32149 (recorded as assumed)",
    )
    ap.add_argument("--name", default=None, help="area id (default: folder name)")
    ap.add_argument("--description", default="", help="free text for area.toml")
    src = ap.add_mutually_exclusive_group(required=True)
    src.add_argument("--failures", type=Path, help="failure polygons (any OGR)")
    src.add_argument(
        "--source-mask", type=Path, help="grid: source cells have data and are not 0"
    )
    ap.add_argument(
        "--depth", type=Path, help="grid of failure depth (m, sign ignored)"
    )
    ap.add_argument(
        "--depth-attribute", help="depth column (m) of --failures, without --depth"
    )
    ap.add_argument(
        "--default-depth",
        type=float,
        default=None,
        help="depth (m) where none is given (area.toml; the loader's default is 2)",
    )
    ap.add_argument("--observed", type=Path, help="observed affected-area polygons")
    ap.add_argument(
        "--observed-mask", type=Path, help="grid: observed cells have data, not 0"
    )
    ap.add_argument(
        "--observed-dod",
        type=Path,
        help="DEM of difference: observed where it has data and |DoD| > threshold",
    )
    ap.add_argument(
        "--dod-threshold",
        type=float,
        default=0.0,
        help="smallest |DoD| (m) counted as change (default 0: any change)",
    )
    ap.add_argument(
        "--covariate",
        action="append",
        default=[],
        metavar="NAME=PATH[:categorical]",
        help="a covariate raster copied into covariates/ (repeatable)",
    )
    ap.add_argument(
        "--measured",
        action="append",
        default=[],
        metavar="NAME=PATH",
        help="a grid on the DEM's grid kept as measured/NAME.tif for reference, "
        "never read by the model (repeatable)",
    )
    ap.add_argument(
        "--attach",
        action="append",
        default=[],
        type=Path,
        metavar="FILE",
        help="a file copied verbatim into the folder, e.g. SOURCE.md (repeatable)",
    )
    ap.add_argument(
        "--note",
        action="append",
        default=[],
        metavar="TEXT",
        help="a paragraph appended to the folder's README.md (repeatable)",
    )
    ap.add_argument("--force", action="store_true", help="replace an existing area")
    ap.add_argument(
        "--verbose", action="store_true", help="the full trace of errors and warnings"
    )
    return ap.parse_args(argv)


def main(argv=None, prog=PROG, command=("python", "pipelines/make_area.py")):
    """Run the command; returns the exit code.

    ``command`` is how the command was called, recorded (with ``argv``) in the
    area's README.md.
    """
    argv = sys.argv[1:] if argv is None else list(argv)
    args = parse_args(argv, prog)
    from .messages import one_line_warnings

    with one_line_warnings(prog, verbose=args.verbose):
        return _main(args, argv, prog, command)


def _main(args, argv, prog, command):
    from ..io.importer import make_area, parse_covariate, parse_named_path
    from .messages import print_error

    try:
        covariates = [parse_covariate(s) for s in args.covariate]
        measured = dict(parse_named_path(s, "measured grid") for s in args.measured)
        report = make_area(
            args.out,
            dem=args.dem,
            name=args.name,
            description=args.description,
            crs=args.crs,
            failures=args.failures,
            depth_attribute=args.depth_attribute,
            source_mask=args.source_mask,
            depth=args.depth,
            default_depth_m=args.default_depth,
            observed=args.observed,
            observed_mask=args.observed_mask,
            observed_dod=args.observed_dod,
            dod_threshold=args.dod_threshold,
            covariates=covariates,
            measured=measured,
            attach=args.attach,
            notes=args.note,
            command=[*command, *argv],
            overwrite=args.force,
        )
    except (ValueError, TypeError, OSError) as exc:
        print_error(prog, exc, verbose=args.verbose)
        return 2
    geo, f = report.geo, report.failures
    crs = f"{geo.crs.to_string()}{' (assumed)' if report.crs_assumed else ''}"
    print(
        f"DEM {geo.nrows} x {geo.ncols} cells of {geo.dx:g} m, {crs}; "
        f"{len(f)} failure{'' if len(f) == 1 else 's'} "
        f"({int(f['cells'].sum())} cells"
        + (f", {f['volume_m3'].sum():.0f} m3" if "volume_m3" in f.columns else "")
        + ")"
    )
    if report.observed_cells is not None:
        print(
            f"observed: {report.observed_cells} cells in "
            f"{report.observed_polygons} polygons"
        )
    print(f"wrote {report.folder}/: {', '.join(report.files)}")
    return 0
