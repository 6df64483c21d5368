"""The catalogue of bad inputs: one entry per kind, with how to provoke it.

Each case is ``(id, layer, make, fragment)``: ``make(tmp_path)`` returns the
command-line arguments of ``run_area.py`` (layers "cli", "io" and "output",
and "warning" for input that runs but is named in a one-line warning) or a
callable that builds the component (layer "component"); ``fragment`` must
appear in the one-line message. Arguments without ``--out`` get one in
tmp_path. ``tests/test_catalogue.py`` runs them all and
``docs/scripts/make_reliability.py`` turns them into docs/reliability.md.
"""

import importlib.util
import math
from pathlib import Path

import geopandas as gpd
import numpy as np
import rasterio
from landlab import HexModelGrid, RasterModelGrid
from shapely.geometry import Polygon, box

from landlab_dipm import DepthIntegratedParticleMethod as Comp

_HERE = Path(__file__).resolve().parent
_spec = importlib.util.spec_from_file_location(
    "_catalogue_area", _HERE / "pipeline" / "conftest.py"
)
_area = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_area)
write_area = _area.write_area
CRS = _area.CRS
LEFT, TOP = 10000.0, 50000.0


def _area_dir(tmp):
    return write_area(Path(tmp) / "area")


def _edit_toml(tmp, old, new):
    a = _area_dir(tmp)
    text = (a / "area.toml").read_text()
    assert old in text
    (a / "area.toml").write_text(text.replace(old, new))
    return [str(a)]


def _rewrite_dem(tmp, **profile_changes):
    a = _area_dir(tmp)
    with rasterio.open(a / "dem.tif") as src:
        data, prof = src.read(1), src.profile
    prof.update(profile_changes)
    values = profile_changes.pop("_values", None)
    with rasterio.open(a / "dem.tif", "w", **prof) as dst:
        dst.write(data if values is None else values, 1)
    return [str(a)]


def _failures(tmp, geoms, crs=CRS, depth=2.0):
    a = _area_dir(tmp)
    (a / "failures.gpkg").unlink()
    gdf = gpd.GeoDataFrame({"depth_m": [depth] * len(geoms)}, geometry=geoms, crs=crs)
    gdf.to_file(a / "failures.gpkg")
    return [str(a)]


def _edit_raster(tmp, rel, edit, *extra):
    """The area with raster ``rel`` rewritten by ``edit(data, profile)``."""
    a = _area_dir(tmp)
    with rasterio.open(a / rel) as src:
        data, prof = src.read(1), src.profile
    data = edit(data, prof)
    with rasterio.open(a / rel, "w", **prof) as dst:
        dst.write(data, 1)
    return [str(a), *extra]


def _nodata_under_failure(data, prof):
    data[18:22, 8:10] = prof["nodata"]
    return data


def _moved_far(data, prof):
    prof["transform"] = rasterio.transform.from_origin(LEFT + 1e5, TOP, 10, 10)
    return data


def _hole_on_path(data, prof):
    data[17:24, 15:22] = prof["nodata"]  # 7 x 7 cells downhill of the failure
    return data


def _untagged_fill(data, prof):
    data[0:3, 50:60] = -9999.0
    prof["nodata"] = None
    return data


def _left_half(data, prof):
    prof["width"] = 30
    return data[:, :30].copy()


def _failures_no_crs(tmp):
    a = _area_dir(tmp)
    (a / "failures.gpkg").unlink()
    gdf = gpd.GeoDataFrame(
        {"depth_m": [2.0]}, geometry=[box(LEFT + 60, TOP - 230, LEFT + 120, TOP - 170)]
    )
    gdf.to_file(a / "failures.shp")
    (a / "failures.prj").unlink(missing_ok=True)
    text = (a / "area.toml").read_text().replace('"failures.gpkg"', '"failures.shp"')
    (a / "area.toml").write_text(text)
    return [str(a)]


def _missing(tmp, name):
    a = _area_dir(tmp)
    (a / name).unlink()
    return [str(a)]


def _garbage(tmp, name):
    a = _area_dir(tmp)
    (a / name).write_bytes(b"this is not a raster at all")
    return [str(a)]


def _user_folder(tmp):
    mine = Path(tmp) / "mine"
    mine.mkdir()
    (mine / "notes.txt").write_text("keep")
    return [str(_area_dir(tmp)), "--out", str(mine)]


def _previous_output_with_user_file(tmp):
    out = Path(tmp) / "prev"
    out.mkdir()
    (out / "manifest.json").write_text(
        '{"tool": "landlab-dipm", "kind": "run", "files": ["map.png"]}'
    )
    (out / "map.png").write_bytes(b"png")
    (out / "notes.txt").write_text("mine")
    return [str(_area_dir(tmp)), "--out", str(out)]


def _out_is_area(tmp):
    a = str(_area_dir(tmp))
    return [a, "--out", a]


def _out_is_a_file(tmp, sub=""):
    afile = Path(tmp) / "afile"
    afile.write_text("x")
    return [str(_area_dir(tmp)), "--out", str(afile / sub) if sub else str(afile)]


def _without_default_depth(tmp, depths):
    a = _area_dir(tmp)
    text = (a / "area.toml").read_text().replace("default_depth_m = 2.0\n", "")
    (a / "area.toml").write_text(text)
    if depths is not None:
        _write_failures(a, depths)
    return [str(a)]


def _write_failures(a, depths):
    """Two failures side by side on the slope, with these depths."""
    y = TOP - 200
    geoms = [
        box(LEFT + 60, y - 60, LEFT + 120, y - 5),
        box(LEFT + 60, y + 5, LEFT + 120, y + 60),
    ]
    (a / "failures.gpkg").unlink()
    gpd.GeoDataFrame({"depth_m": depths}, geometry=geoms, crs=CRS).to_file(
        a / "failures.gpkg"
    )


def _null_depth_with_default(tmp):
    a = _area_dir(tmp)
    _write_failures(a, [2.0, None])
    return [str(a), "--max-time", "20"]


def _duplicated_failure(tmp):
    f = box(LEFT + 60, TOP - 230, LEFT + 120, TOP - 170)
    return _failures(tmp, [f, f])


def _two_layers(tmp):
    a = _area_dir(tmp)
    other = gpd.GeoDataFrame(
        {"depth_m": [1.0]},
        geometry=[box(LEFT + 60, TOP - 100, LEFT + 90, TOP - 70)],
        crs=CRS,
    )
    other.to_file(a / "failures.gpkg", layer="aaa_draft")
    return [str(a)]


def _grid(shape=(10, 10), dx=10.0):
    g = RasterModelGrid(shape, xy_spacing=dx)
    g.add_zeros("topographic__elevation", at="node")
    return g


def _hex():
    g = HexModelGrid((5, 5))
    g.add_zeros("topographic__elevation", at="node")
    return g


def _nan_under():
    g = _grid()
    g.at_node["topographic__elevation"][44] = np.nan
    g.add_zeros("landslide__source_thickness", at="node")[44] = 1.0
    return g


def _neg_thickness():
    g = _grid()
    g.add_zeros("landslide__source_thickness", at="node")[3] = -0.5
    return g


def _outside():
    return {"x": np.array([5000.0]), "y": np.array([5.0]), "volume": np.ones(1)}


def _run_dt(dt):
    def run():
        Comp(_grid()).run_one_step(dt)

    return run


SELF_INTERSECTING = Polygon(
    [
        (LEFT + 60, TOP - 230),
        (LEFT + 120, TOP - 170),
        (LEFT + 120, TOP - 230),
        (LEFT + 60, TOP - 170),
    ]
)

CASES = [
    # --- component -------------------------------------------------------
    ("non-raster grid", "component", lambda t: lambda: Comp(_hex()), "RasterModelGrid"),
    (
        "missing elevation field",
        "component",
        lambda t: lambda: Comp(RasterModelGrid((5, 5))),
        "topographic__elevation",
    ),
    (
        "non-square grid cells",
        "component",
        lambda t: lambda: Comp(_grid_ns()),
        "square",
    ),
    (
        "Manning's n <= 0",
        "component",
        lambda t: lambda: Comp(_grid(), manning_n=0),
        "manning_n",
    ),
    (
        "Manning's n not a number",
        "component",
        lambda t: lambda: Comp(_grid(), manning_n="x"),
        "manning_n",
    ),
    (
        "i_cr >= 90 degrees",
        "component",
        lambda t: lambda: Comp(_grid(), critical_angle_deg=90),
        "critical_angle_deg",
    ),
    (
        "i_cr < 0",
        "component",
        lambda t: lambda: Comp(_grid(), critical_angle_deg=-3),
        "critical_angle_deg",
    ),
    (
        "density <= 0",
        "component",
        lambda t: lambda: Comp(_grid(), density=0),
        "density",
    ),
    (
        "d_lim/d0 <= 1",
        "component",
        lambda t: lambda: Comp(_grid(), d_lim_ratio=1),
        "d_lim_ratio",
    ),
    (
        "negative source thickness",
        "component",
        lambda t: lambda: Comp(_neg_thickness()),
        "landslide__source_thickness",
    ),
    (
        "NaN elevation under particles",
        "component",
        lambda t: lambda: Comp(_nan_under()),
        "NaN",
    ),
    (
        "particles outside the grid",
        "component",
        lambda t: lambda: Comp(_grid(), particles=_outside()),
        "outside the grid",
    ),
    ("time step dt <= 0", "component", lambda t: _run_dt(0.0), "dt"),
    ("time step dt not finite", "component", lambda t: _run_dt(math.inf), "dt"),
    (
        "effect that is not an Effect",
        "component",
        lambda t: lambda: Comp(_grid(), effects=[42]),
        "Effect",
    ),
    # --- study area (io) ----------------------------------------------------
    ("unknown area name", "io", lambda t: ["no_such_area"], "no_such_area"),
    ("area.toml missing", "io", lambda t: _missing(t, "area.toml"), "area.toml"),
    (
        "area.toml unknown key",
        "io",
        lambda t: _edit_toml(t, 'dem = "dem.tif"', 'dem = "dem.tif"\ndemm = "x"'),
        "demm",
    ),
    (
        "area.toml wrong type",
        "io",
        lambda t: _edit_toml(t, "default_depth_m = 2.0", 'default_depth_m = "deep"'),
        "default_depth_m",
    ),
    (
        "path outside the area folder",
        "io",
        lambda t: _edit_toml(t, 'dem = "dem.tif"', 'dem = "../../etc/passwd"'),
        "outside",
    ),
    ("DEM file missing", "io", lambda t: _missing(t, "dem.tif"), "dem.tif"),
    ("DEM unreadable", "io", lambda t: _garbage(t, "dem.tif"), "dem.tif"),
    ("DEM without CRS", "io", lambda t: _rewrite_dem(t, crs=None), "CRS"),
    (
        "DEM in degrees",
        "io",
        lambda t: _rewrite_dem(
            t,
            crs="EPSG:4326",
            transform=rasterio.transform.from_origin(141.9, 42.7, 0.0001, 0.0001),
        ),
        "degrees",
    ),
    (
        "DEM with non-square cells",
        "io",
        lambda t: _rewrite_dem(
            t, transform=rasterio.transform.from_origin(LEFT, TOP, 10.0, 5.0)
        ),
        "square",
    ),
    (
        "failures file missing",
        "io",
        lambda t: _missing(t, "failures.gpkg"),
        "failures.gpkg",
    ),
    ("failure layer empty", "io", lambda t: _failures(t, []), "failures.gpkg"),
    (
        "failures entirely outside the DEM",
        "io",
        lambda t: _failures(t, [box(LEFT + 1e4, TOP - 100, LEFT + 1e4 + 50, TOP - 50)]),
        "outside",
    ),
    (
        "failures partly outside the DEM",
        "io",
        lambda t: _failures(t, [box(LEFT - 30, TOP - 230, LEFT + 60, TOP - 170)]),
        "outside",
    ),
    ("failures without CRS", "io", _failures_no_crs, "CRS"),
    (
        "failure depth <= 0",
        "io",
        lambda t: _failures(
            t, [box(LEFT + 60, TOP - 230, LEFT + 120, TOP - 170)], depth=-1.0
        ),
        "depth",
    ),
    (
        "no elevation under a failure",
        "io",
        lambda t: _edit_raster(t, "dem.tif", _nodata_under_failure),
        "no elevation under",
    ),
    (
        "covariate not overlapping the DEM",
        "io",
        lambda t: _edit_raster(t, "covariates/landcover.tif", _moved_far),
        "landcover",
    ),
    (
        "observed file unreadable",
        "io",
        lambda t: _garbage(t, "observed.gpkg"),
        "observed.gpkg",
    ),
    # --- command line -------------------------------------------------------
    (
        "--manning-n negative",
        "cli",
        lambda t: [str(_area_dir(t)), "--manning-n", "-0.1"],
        "manning_n",
    ),
    (
        "--critical-angle 95",
        "cli",
        lambda t: [str(_area_dir(t)), "--critical-angle", "95"],
        "critical_angle_deg",
    ),
    ("--spacing 0", "cli", lambda t: [str(_area_dir(t)), "--spacing", "0"], "spacing"),
    (
        "--effect unknown name",
        "cli",
        lambda t: [str(_area_dir(t)), "--effect", "no_such_effect"],
        "no_such_effect",
    ),
    (
        "--effect module:Class that does not import",
        "cli",
        lambda t: [str(_area_dir(t)), "--effect", "no_such_module_xyz:Thing"],
        "no_such_module_xyz",
    ),
    (
        "--reproduce with a missing manifest",
        "cli",
        lambda t: ["--reproduce", str(Path(t) / "none" / "manifest.json")],
        "manifest",
    ),
    # --- output folder --------------------------------------------------------
    ("--out a folder of the user's files", "output", _user_folder, "did not write"),
    (
        "--out a previous output with a user's file in it",
        "output",
        _previous_output_with_user_file,
        "notes.txt",
    ),
    ("--out the area folder itself", "output", _out_is_area, "holds the area folder"),
    (
        "--out another area folder",
        "output",
        lambda t: [str(_area_dir(t)), "--out", str(_area_dir(Path(t) / "b"))],
        "is a study-area folder",
    ),
    ("--out an existing file", "output", _out_is_a_file, "is a file"),
    (
        "--out inside a file",
        "output",
        lambda t: _out_is_a_file(t, "sub"),
        "is a file, not a folder",
    ),
    (
        "--out the current folder",
        "output",
        lambda t: [str(_area_dir(t)), "--out", "."],
        "current folder",
    ),
    (
        "--out on a file system that cannot be written",
        "output",
        lambda t: [str(_area_dir(t)), "--out", "/proc/landlab_dipm_out"],
        "cannot be written",
    ),
    # --- silent defaults, now refused ----------------------------------------
    (
        "depth_attribute naming a missing column",
        "io",
        lambda t: _edit_toml(
            t, 'depth_attribute = "depth_m"', 'depth_attribute = "depth"'
        ),
        "has no attribute 'depth'",
    ),
    (
        "null depths without default_depth_m",
        "io",
        lambda t: _without_default_depth(t, [2.0, None]),
        "no depth in 'depth_m'",
    ),
    ("duplicated failure", "io", _duplicated_failure, "overlap"),
    ("failures file with two layers", "io", _two_layers, "has 2 layers"),
    (
        "no-data hole on a runout path",
        "io",
        lambda t: _edit_raster(t, "dem.tif", _hole_on_path),
        "no-data cells",
    ),
    (
        "untagged -9999 fill in the DEM",
        "io",
        lambda t: _edit_raster(t, "dem.tif", _untagged_fill),
        "no nodata tag",
    ),
    (
        "unknown no-data policy",
        "io",
        lambda t: _edit_toml(t, "[failures]", '[dem]\nnodata = "ignore"\n\n[failures]'),
        "dem.nodata",
    ),
    # --- runs, but says so in one line ----------------------------------------
    (
        "null depths with default_depth_m",
        "warning",
        _null_depth_with_default,
        "1 failures without depth use default_depth_m 2",
    ),
    (
        "covariate covering half the DEM",
        "warning",
        lambda t: _edit_raster(
            t, "covariates/landcover.tif", _left_half, "--max-time", "20"
        ),
        "(50 %)",
    ),
    (
        "run ending at max_time still moving",
        "warning",
        lambda t: [str(_area_dir(t)), "--max-time", "2"],
        "still moving at max_time",
    ),
]


def _grid_ns():
    g = RasterModelGrid((5, 5), xy_spacing=(10.0, 5.0))
    g.add_zeros("topographic__elevation", at="node")
    return g


def load_cli():
    spec = importlib.util.spec_from_file_location(
        "_run_area_cli", _HERE.parent / "pipelines" / "run_area.py"
    )
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod
