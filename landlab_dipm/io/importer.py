"""Build a study-area folder (``docs/area_format.md``) from grids and vectors.

The library side of ``pipelines/make_area.py``. Inputs:

- a DEM: any GDAL raster (GeoTIFF, ESRI ASCII ``.asc`` with or without its
  ``.prj``). A DEM without a CRS needs ``crs=`` (e.g. ``"EPSG:32149"``); the
  CRS is then recorded as *assumed* in area.toml and README.md.
- failures: a polygon layer (any OGR format), or a source-mask grid on the
  DEM's grid (a cell is a source cell where the grid has data and is not 0),
  polygonised into one (Multi)Polygon per 8-connected patch of cells. A depth
  grid on the DEM's grid gives each failure ``depth_m`` = mean |depth| and
  ``volume_m3`` = sum |depth| x cell area over its cells (cell centres inside
  the polygon, the loader's rule).
- the observed affected area: a polygon layer, or grids on the DEM's grid: an
  observed mask (data and not 0) and/or a DEM of difference (data and
  |DoD| > threshold, default 0: any change). Observed = those cells united with
  the source cells (the affected area is collapsed + inundated), polygonised
  per 8-connected patch.
- covariates (any raster with a CRS, or a CRS-less one on the DEM's grid),
  copied as GeoTIFF into ``covariates/``; measured grids kept for reference
  under ``measured/`` and not named in area.toml (e.g. the DoD itself, which
  the model must not see); text files attached verbatim (e.g. SOURCE.md).

Grids "on the DEM's grid" must have the DEM's shape and transform (and its CRS
or none): anything else is an :class:`AreaError` naming the file. Everything is
read and checked before anything is written; the folder is filled as a hidden
sibling, loaded back with :func:`~landlab_dipm.io.area.load_area` and only then
swapped in (:class:`~landlab_dipm.io.writers.OutputFolder`).
"""

import hashlib
import json
import math
import re
import shlex
import shutil
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import geopandas as gpd
import numpy as np
import pyproj
import rasterio
import rasterio.features
import rasterio.shutil
import shapely
from rasterio.crs import CRS
from rasterio.errors import CRSError, RasterioError
from scipy import ndimage
from shapely.geometry import shape as to_shape

from .area import load_area
from .config import CONFIG_NAME, COVARIATE_KINDS
from .errors import AreaError
from .raster import _north_up, read_dem
from .vectors import nodes_under, read_polygons
from .writers import OutputFolder, atomic_path, write_geopackage, write_geotiff

__all__ = [
    "CovariateInput",
    "ImportReport",
    "make_area",
    "mask_to_polygons",
    "parse_covariate",
    "parse_named_path",
    "read_aligned",
]

DEM_NAME = "dem.tif"
FAILURES_NAME = "failures.gpkg"
OBSERVED_NAME = "observed.gpkg"
README_NAME = "README.md"
_RESERVED = {
    CONFIG_NAME,
    DEM_NAME,
    FAILURES_NAME,
    OBSERVED_NAME,
    README_NAME,
    "covariates",
    "measured",
}
_KEY = re.compile(r"[A-Za-z0-9_-]+")
_EIGHT = np.ones((3, 3), dtype=int)


@dataclass(frozen=True)
class CovariateInput:
    """A covariate to copy into the area: ``covariates/<name>.tif``.

    Attributes
    ----------
    name : str
        TOML bare key: letters, digits, ``_``, ``-``.
    path : pathlib.Path
    kind : str
        ``"continuous"`` or ``"categorical"``.
    """

    name: str
    path: Path
    kind: str = "continuous"


@dataclass
class ImportReport:
    """What :func:`make_area` wrote.

    Attributes
    ----------
    folder : pathlib.Path
    geo : RasterGeo
        The DEM grid.
    crs_assumed : bool
        True when the DEM carried no CRS and ``crs=`` was assigned.
    failures : geopandas.GeoDataFrame
        As written (``failure_id``, ``cells``, ``area_m2``, ``depth_m`` and
        ``volume_m3`` when a depth grid was given, any attributes of a vector
        input).
    observed_cells : int or None
        Cells of the observed area (cell-centre rule), None without one.
    observed_polygons : int or None
    files : list of str
        Paths written, relative to the folder.
    """

    folder: Path
    geo: object
    crs_assumed: bool
    failures: object
    observed_cells: int | None
    observed_polygons: int | None
    files: list = field(default_factory=list)


def parse_named_path(spec, what="value"):
    """Split ``"NAME=PATH"``; NAME must be a TOML bare key.

    Examples
    --------
    >>> parse_named_path("dod=grids/DoD.asc")
    ('dod', PosixPath('grids/DoD.asc'))
    >>> parse_named_path("no name")
    Traceback (most recent call last):
    ...
    ValueError: value 'no name' must be NAME=PATH
    """
    name, sep, path = str(spec).partition("=")
    name = name.strip()
    if not sep or not name or not path:
        raise ValueError(f"{what} {spec!r} must be NAME=PATH")
    if not _KEY.fullmatch(name):
        raise ValueError(
            f"{what} {spec!r}: NAME must be letters, digits, '_' or '-' only"
        )
    return name, Path(path)


def parse_covariate(spec):
    """A :class:`CovariateInput` from ``"name=path[:categorical|:continuous]"``.

    Examples
    --------
    >>> parse_covariate("landcover=lc.tif:categorical")
    CovariateInput(name='landcover', path=PosixPath('lc.tif'), kind='categorical')
    >>> parse_covariate("wetness=twi.tif").kind
    'continuous'
    """
    name, path = parse_named_path(spec, "covariate")
    kind = "continuous"
    head, sep, tail = str(path).rpartition(":")
    if sep and tail in COVARIATE_KINDS:
        path, kind = Path(head), tail
    return CovariateInput(name, path, kind)


def _need(path, label=None):
    path = Path(path)
    if not path.is_file():
        raise AreaError(label or path, "file not found")
    return path


def _crs_name(crs):
    epsg = crs.to_epsg()
    return f"EPSG:{epsg}" if epsg else crs.to_string()


def _read_crs(path, label):
    try:
        with rasterio.open(path) as src:
            return src.crs
    except RasterioError as exc:
        raise AreaError(label, f"cannot be read as a raster ({exc})") from exc


def _describe(shape, transform):
    return (
        f"{shape[0]} x {shape[1]} cells of {transform.a:g} m, "
        f"top-left corner ({transform.c:.6f}, {transform.f:.6f})"
    )


def read_aligned(path, geo, *, label=None):
    """Band 1 of a grid that must lie on the DEM's grid, values at node.

    Parameters
    ----------
    path : path-like
        Any GDAL raster with the DEM's shape and transform (south-up is turned
        north-up first), in the DEM's CRS or with none.
    geo : RasterGeo
        The DEM grid.
    label : str, optional
        The file's name in messages.

    Returns
    -------
    ndarray of float64
        At node (lower-left first), NaN where the grid has no data.

    Raises
    ------
    AreaError
        Missing or unreadable file, another CRS, another shape or transform.
    """
    label = str(path) if label is None else label
    _need(path, label)
    try:
        with rasterio.open(path) as src:
            crs, transform = src.crs, src.transform
            band = src.read(1, masked=True).astype(np.float64).filled(np.nan)
    except RasterioError as exc:
        raise AreaError(label, f"cannot be read as a raster ({exc})") from exc
    if crs is not None and CRS.from_user_input(crs) != geo.crs:
        raise AreaError(
            label,
            f"is in {_crs_name(crs)}, the DEM in {_crs_name(geo.crs)}: "
            "warp it onto the DEM's grid first (gdalwarp -t_srs -te -tr)",
        )
    band, transform, _ = _north_up(band, transform, label)
    tol = 1e-6 * geo.dx
    same = band.shape == geo.shape and all(
        math.isclose(a, b, abs_tol=tol)
        for a, b in zip(transform[:6], geo.transform[:6], strict=True)
    )
    if not same:
        raise AreaError(
            label,
            f"is not aligned with the DEM: {_describe(band.shape, transform)}, "
            f"the DEM {_describe(geo.shape, geo.transform)}",
        )
    band[~np.isfinite(band)] = np.nan
    return geo.to_node_order(band)


def _set_cells(values, threshold=0.0):
    """Cells with data and |value| > threshold."""
    with np.errstate(invalid="ignore"):
        return np.isfinite(values) & (np.abs(values) > threshold)


def mask_to_polygons(mask, geo):
    """One (Multi)Polygon per 8-connected patch of a mask at node.

    Parameters
    ----------
    mask : array-like of bool
        At node (lower-left first).
    geo : RasterGeo

    Returns
    -------
    geopandas.GeoDataFrame
        ``cells`` and ``area_m2`` per patch, patches in raster order (top row
        first), in the DEM's CRS. Cells touching only at a corner belong to
        one patch, whose geometry is then a MultiPolygon.

    Examples
    --------
    >>> import numpy as np
    >>> from affine import Affine
    >>> from landlab_dipm.io.raster import RasterGeo
    >>> geo = RasterGeo("EPSG:32654", Affine(10, 0, 0, 0, -10, 30), (3, 3), 10)
    >>> band = np.array([[1, 0, 0], [0, 1, 0], [0, 0, 0]], bool)  # diagonal pair
    >>> gdf = mask_to_polygons(geo.to_node_order(band), geo)
    >>> gdf["cells"].tolist(), gdf.geometry[0].geom_type, float(gdf.area[0])
    ([2], 'MultiPolygon', 200.0)
    """
    band = geo.to_band(np.asarray(mask, dtype=bool))
    labels, n = ndimage.label(band, structure=_EIGHT)
    parts = [[] for _ in range(n)]
    for geom, value in rasterio.features.shapes(
        labels.astype(np.int32), mask=labels > 0, transform=geo.transform
    ):
        parts[int(value) - 1].append(to_shape(geom))
    geoms = [shapely.make_valid(shapely.unary_union(p)) for p in parts]
    cells = np.bincount(labels.ravel(), minlength=n + 1)[1:]
    return gpd.GeoDataFrame(
        {"cells": cells.astype(np.int64), "area_m2": cells * geo.dx**2},
        geometry=geoms,
        crs=geo.crs,
    )


def _cells_of(geoms, geo):
    """Nodes under each polygon (cell centres; touched cells if none)."""
    out = []
    for geom in geoms:
        nodes = nodes_under(geom, geo)
        if nodes.size == 0:
            nodes = nodes_under(geom, geo, all_touched=True)
        out.append(nodes)
    return out


def _add_depths(failures, cells, depth, geo, label):
    """``depth_m`` (mean |depth|) and ``volume_m3`` (sum |depth| x cell area)."""
    means, volumes = [], []
    for fid, nodes in zip(failures["failure_id"], cells, strict=True):
        d = np.abs(depth[nodes])
        d = d[np.isfinite(d)]
        if d.size == 0 or d.sum() <= 0:
            raise AreaError(
                label, f"has no depth > 0 under failure {fid} ({nodes.size} cells)"
            )
        if d.size < nodes.size:
            warnings.warn(
                f"{label}: {nodes.size - d.size} of the {nodes.size} cells of "
                f"failure {fid} have no depth: left out of its mean and volume",
                stacklevel=3,
            )
        means.append(float(d.mean()))
        volumes.append(float(d.sum() * geo.dx**2))
    if "depth_m" in failures.columns:
        warnings.warn(
            f"{label}: the failures' own 'depth_m' is kept as 'depth_m_in_file'; "
            "'depth_m' comes from the depth grid",
            stacklevel=3,
        )
        failures = failures.rename(columns={"depth_m": "depth_m_in_file"})
    failures["depth_m"] = means
    failures["volume_m3"] = volumes
    return failures


def _count(n, noun):
    """``"1 polygon"``, ``"2 polygons"``."""
    return f"{n} {noun}{'' if n == 1 else 's'}"


def _command_block(command):
    """A command (string or argv list) with one option per line."""
    if isinstance(command, str):
        return command
    parts = [[]]
    for token in command:
        if str(token).startswith("--") and parts[-1]:
            parts.append([])
        parts[-1].append(str(token))
    return " \\\n  ".join(shlex.join(p) for p in parts)


def _sha256(path):
    digest = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def _toml_string(text):
    # JSON's escapes (\" \\ \n \uXXXX) are valid in TOML basic strings.
    return json.dumps(str(text), ensure_ascii=False)


def _area_toml(
    name,
    description,
    *,
    observed,
    covariates,
    depth_attribute,
    default_depth_m,
    crs_note,
):
    lines = [
        "# Written by pipelines/make_area.py (landlab_dipm.io.importer).",
    ]
    if crs_note:
        lines.append(f"# {crs_note}")
    lines += [
        f"name = {_toml_string(name)}",
        f"description = {_toml_string(description)}",
        "",
        "[inputs]",
        f'dem = "{DEM_NAME}"',
        f'failures = "{FAILURES_NAME}"',
    ]
    if observed:
        lines.append(f'observed = "{OBSERVED_NAME}"')
    if covariates:
        items = ", ".join(f'{c.name} = "covariates/{c.name}.tif"' for c in covariates)
        lines.append(f"covariates = {{ {items} }}")
    for cov in covariates:
        lines += ["", f"[covariates.{cov.name}]", f'kind = "{cov.kind}"']
    table = []
    if depth_attribute is not None:
        table.append(f"depth_attribute = {_toml_string(depth_attribute)}")
    if default_depth_m is not None:
        table.append(f"default_depth_m = {float(default_depth_m)!r}")
    if table:
        lines += ["", "[failures]", *table]
    return "\n".join(lines) + "\n"


def _copy_covariate(cov, tmp_root, geo, label):
    """Copy a covariate as GeoTIFF; a CRS-less one must be on the DEM grid."""
    _need(cov.path, label)
    crs = _read_crs(cov.path, label)
    if crs is None:
        read_aligned(cov.path, geo, label=label)  # refuses it if not on the grid
    dest = tmp_root / "covariates" / f"{cov.name}.tif"
    with atomic_path(dest) as tmp:
        try:
            rasterio.shutil.copy(
                cov.path, tmp, driver="GTiff", COMPRESS="DEFLATE", TILED="YES"
            )
            if crs is None:
                with rasterio.open(tmp, "r+") as dst:
                    dst.crs = geo.crs
        except (RasterioError, CRSError) as exc:
            raise AreaError(label, f"cannot be copied as GeoTIFF ({exc})") from exc
    return crs is None


def _readme(name, description, *, command, notes, crs_line, inputs, files, summary):
    out = [f"# Study area `{name}`", ""]
    if description:
        out += [description, ""]
    out += [
        "A study-area folder in the format of `docs/area_format.md`, built by "
        "`pipelines/make_area.py`.",
        "",
        "## CRS",
        "",
        crs_line,
        "",
    ]
    if summary:
        out += ["## Content", "", *[f"- {s}" for s in summary], ""]
    out += ["## Files", "", "| file | what |", "|---|---|"]
    out += [f"| `{f}` | {what} |" for f, what in files]
    out += ["", "## How it was built", ""]
    if command:
        out += [
            "From the repository root:",
            "",
            "```bash",
            _command_block(command),
            "```",
            "",
        ]
    out += ["Inputs (SHA-256 of the files as read):", "", "| role | file | sha256 |"]
    out += ["|---|---|---|"]
    out += [f"| {role} | `{p}` | `{_sha256(p)}` |" for role, p in inputs]
    for note in notes:
        out += ["", note]
    return "\n".join(out) + "\n"


def _out_folder(out_dir, overwrite):
    out = Path(out_dir)
    if out.exists():
        if not out.is_dir():
            raise AreaError(out, "exists and is not a folder")
        if any(out.iterdir()):
            if not (out / CONFIG_NAME).is_file():
                raise AreaError(
                    out, "exists, is not empty and holds no area.toml: not replaced"
                )
            if not overwrite:
                raise AreaError(
                    out, "holds an area already: replace it with overwrite (--force)"
                )
    return out


def _dem_crs(dem, crs):
    """The DEM's CRS: its own, or ``crs`` when it has none (then assumed)."""
    file_crs = _read_crs(dem, str(dem))
    if crs is not None:
        try:
            crs = CRS.from_user_input(crs)
        except CRSError as exc:
            raise ValueError(f"crs {crs!r} is not a CRS ({exc})") from exc
    if file_crs is None and crs is None:
        raise AreaError(dem, "has no CRS: give its CRS (--crs EPSG:...) or add a .prj")
    if file_crs is not None and crs is not None and file_crs != crs:
        raise AreaError(
            dem,
            f"is in {_crs_name(file_crs)}, not {_crs_name(crs)} as given: "
            "drop --crs, or reproject the DEM (gdalwarp -t_srs)",
        )
    return crs, file_crs is None


def _crs_texts(geo, dem, assumed):
    """The README's CRS paragraph and, for an assumed CRS, a short note."""
    full = f"{_crs_name(geo.crs)} ({pyproj.CRS.from_user_input(geo.crs).name})"
    if not assumed:
        return f"{full}, as read from `{dem.name}`.", None
    line = (
        f"{full} was **assumed**: the DEM file `{dem.name}` carries no CRS and this "
        "one was assigned with `--crs`. It is not stated by the data."
    )
    return line, f"CRS {_crs_name(geo.crs)} assumed: the DEM file {dem.name} has none."


def _read_failures(geo, z, *, failures, source_mask, depth, depth_attribute, inputs):
    """Failure polygons, their cells, the source cells and the depth column."""
    if source_mask is not None:
        label = str(source_mask)
        src_cells = _set_cells(read_aligned(source_mask, geo, label=label))
        inputs.append(("source mask", Path(source_mask)))
        if not src_cells.any():
            raise AreaError(label, "has no source cells (data and not 0)")
        fails = mask_to_polygons(src_cells, geo)
        fails.insert(0, "failure_id", np.arange(len(fails), dtype=np.int64))
    else:
        label = str(failures)
        fails = read_polygons(failures, geo, what="failures", label=label)
        inputs.append(("failures", Path(failures)))
        if depth_attribute is not None and depth_attribute not in fails.columns:
            raise AreaError(label, f"has no attribute '{depth_attribute}'")
    cells = _cells_of(fails.geometry, geo)
    src_cells = np.zeros(z.size, dtype=bool)
    for fid, nodes in zip(fails["failure_id"], cells, strict=True):
        holes = int(np.isnan(z[nodes]).sum())
        if holes:
            raise AreaError(label, f"failure {fid}: {holes} cells lie on DEM no-data")
        src_cells[nodes] = True
    for column, values in (
        ("cells", [int(n.size) for n in cells]),
        ("area_m2", fails.geometry.area),
    ):
        if column not in fails.columns:
            fails[column] = values
    if depth is not None:
        dlabel = str(depth)
        values = read_aligned(depth, geo, label=dlabel)
        fails = _add_depths(fails, cells, values, geo, dlabel)
        inputs.append(("failure depth", Path(depth)))
        depth_attribute = "depth_m"
    return fails, src_cells, depth_attribute


def _read_observed(geo, src_cells, *, observed, mask, dod, threshold, inputs):
    """Observed polygons (or None) and the rule that made them (or None)."""
    if observed is not None:
        inputs.append(("observed", Path(observed)))
        gdf = read_polygons(observed, geo, what="observed", label=str(observed))
        return gdf, None
    if mask is None and dod is None:
        return None, None
    cells, rules = src_cells.copy(), ["the source cells"]
    if mask is not None:
        cells |= _set_cells(read_aligned(mask, geo, label=str(mask)))
        inputs.append(("observed mask", Path(mask)))
        rules.append("the observed-mask cells with data and not 0")
    if dod is not None:
        cells |= _set_cells(read_aligned(dod, geo, label=str(dod)), threshold)
        inputs.append(("observed DoD", Path(dod)))
        change = "is not 0" if threshold == 0 else f"|DoD| > {threshold:g} m"
        rules.append(f"the cells where the DEM of difference has data and {change}")
    gdf = mask_to_polygons(cells, geo)
    gdf.insert(0, "feature_id", np.arange(len(gdf), dtype=np.int64))
    rule = (
        f"observed affected area: the union of {', '.join(rules)}, "
        "one polygon per 8-connected patch"
    )
    return gdf, rule


def _summary(geo, z, fails, *, from_mask, from_depth, observed_rule):
    out = [
        f"DEM: {geo.nrows} rows x {geo.ncols} columns of {geo.dx:g} m, "
        f"{int(np.isfinite(z).sum())} cells with data, "
        f"{np.nanmin(z):.1f} to {np.nanmax(z):.1f} m",
        f"failures: {_count(len(fails), 'polygon')}, {int(fails['cells'].sum())} cells",
    ]
    if from_depth:
        lo, hi = fails["depth_m"].min(), fails["depth_m"].max()
        depths = f"{lo:.2f} m" if lo == hi else f"{lo:.2f} to {hi:.2f} m"
        out[-1] += (
            f", depth_m {depths} (mean |depth| of the depth grid over each "
            f"failure's cells), volume_m3 {fails['volume_m3'].sum():.0f} m3 in all"
        )
    if from_mask:
        out.append(
            "failure polygons: the source-mask cells with data and not 0, "
            "one polygon per 8-connected patch"
        )
    if observed_rule:
        out.append(observed_rule)
    return out


def _write_geotiff_nan(path, values, geo, description):
    write_geotiff(
        path,
        np.where(np.isfinite(values), values, -9999.0),
        geo,
        dtype="float32",
        nodata=-9999.0,
        description=description,
    )


def _fill(tmp, geo, z, fails, obs_gdf, covariates, measured, attach, files):
    """Write the data files into the temporary folder; list them in ``files``."""
    _write_geotiff_nan(tmp / DEM_NAME, z, geo, "elevation (m)")
    write_geopackage(tmp / FAILURES_NAME, {"failures": fails})
    if obs_gdf is not None:
        write_geopackage(tmp / OBSERVED_NAME, {"observed": obs_gdf})
        files.append((OBSERVED_NAME, "observed affected area (layer `observed`)"))
    for cov in covariates:
        assumed = _copy_covariate(cov, tmp, geo, str(cov.path))
        what = f"covariate `{cov.name}`, {cov.kind}"
        if assumed:
            what += f" (no CRS in the file: the DEM's {_crs_name(geo.crs)})"
        files.append((f"covariates/{cov.name}.tif", what))
    for key, values in measured.items():
        _write_geotiff_nan(tmp / "measured" / f"{key}.tif", values, geo, key)
        files.append(
            (
                f"measured/{key}.tif",
                "measurement kept for reference; not named in area.toml, "
                "not a covariate: the model and the diagnostics never read it",
            )
        )
    for p in attach:
        with atomic_path(tmp / p.name) as part:
            shutil.copyfile(p, part)
        files.append((p.name, "attached verbatim"))


def _write_text(path, text):
    with atomic_path(path) as part:
        part.write_text(text, encoding="utf-8")


def make_area(
    out_dir,
    *,
    dem,
    name=None,
    description="",
    crs=None,
    failures=None,
    depth_attribute=None,
    source_mask=None,
    depth=None,
    default_depth_m=None,
    observed=None,
    observed_mask=None,
    observed_dod=None,
    dod_threshold=0.0,
    covariates=(),
    measured=None,
    attach=(),
    notes=(),
    command=None,
    overwrite=False,
):
    """Build a study-area folder from a DEM, failures and an observed area.

    Parameters
    ----------
    out_dir : path-like
        The folder to write. An existing area folder is replaced only with
        ``overwrite``; another non-empty folder never is.
    dem : path-like
        Any GDAL raster in a projected CRS in metres, square cells.
    name : str, optional
        The area's short id; default the folder's name.
    description : str, optional
    crs : CRS or str, optional
        The DEM's CRS when its file carries none (recorded as assumed). Grids
        without a CRS on the DEM's grid share it. Refused if the DEM has
        another CRS.
    failures : path-like, optional
        Polygon layer of the failures (any OGR format); or ``source_mask``.
    depth_attribute : str, optional
        The failures' depth column (m) of a vector ``failures``.
    source_mask : path-like, optional
        Grid on the DEM's grid: source cells have data and are not 0.
    depth : path-like, optional
        Grid of failure depth (m, sign ignored) on the DEM's grid: gives
        ``depth_m`` and ``volume_m3`` per failure.
    default_depth_m : float, optional
        Written as ``failures.default_depth_m`` (the loader's default is 2 m).
    observed : path-like, optional
        Polygon layer of the observed affected area; or the grids below.
    observed_mask : path-like, optional
        Grid on the DEM's grid: observed cells have data and are not 0.
    observed_dod : path-like, optional
        DEM of difference on the DEM's grid: observed cells have data and
        ``|DoD| > dod_threshold``. With ``observed_mask``, the union.
    dod_threshold : float, optional
        Smallest |DoD| (m) that counts as change; default 0 (any change).
    covariates : sequence of CovariateInput
    measured : dict of str to path-like, optional
        ``{name: grid}`` on the DEM's grid, kept as ``measured/<name>.tif``
        for reference (not named in area.toml: the model never reads them).
    attach : sequence of path-like
        Files copied verbatim into the folder (e.g. SOURCE.md).
    notes : sequence of str
        Paragraphs (Markdown) appended to README.md.
    command : str or sequence of str, optional
        The command that built the folder, recorded in README.md (a list is
        shown one option per line).
    overwrite : bool, optional

    Returns
    -------
    ImportReport

    Raises
    ------
    AreaError
        Missing or unreadable files, no CRS, grids not on the DEM's grid,
        failures outside the DEM or on no-data, empty masks, no depth under a
        failure; any other check of :func:`~landlab_dipm.io.area.load_area`.
    ValueError
        Contradictory arguments (both or neither of ``failures`` and
        ``source_mask``, ``observed`` with observed grids, a bad name).
    """
    if (failures is None) == (source_mask is None):
        raise ValueError(
            "give either failures (a polygon layer) or source_mask (a grid)"
        )
    if observed is not None and (observed_mask is not None or observed_dod is not None):
        raise ValueError("give observed or observed_mask/observed_dod, not both")
    if depth_attribute is not None and (source_mask is not None or depth is not None):
        raise ValueError("depth_attribute is for vector failures without a depth grid")
    if not (math.isfinite(dod_threshold) and dod_threshold >= 0):
        raise ValueError(f"dod_threshold must be >= 0, got {dod_threshold}")
    if default_depth_m is not None and not (
        math.isfinite(default_depth_m) and default_depth_m > 0
    ):
        raise ValueError(f"default_depth_m must be > 0, got {default_depth_m}")
    out = _out_folder(out_dir, overwrite)
    name = out.resolve().name if name is None else str(name)
    if not name.strip():
        raise ValueError("name must not be empty")
    covariates = list(covariates)
    names = [c.name for c in covariates]
    if len(set(names)) != len(names):
        raise ValueError(f"covariate names repeat: {names}")
    measured = {k: Path(v) for k, v in (measured or {}).items()}
    for key in measured:
        if not _KEY.fullmatch(key):
            raise ValueError(f"measured grid name {key!r}: letters, digits, _ or -")
    attach = [Path(p) for p in attach]
    for p in attach:
        if p.name in _RESERVED:
            raise ValueError(f"{p}: '{p.name}' is written by make_area, not attached")
        _need(p)
    if len({p.name for p in attach}) != len(attach):
        raise ValueError("attached files must have different names")

    # Read and check everything before writing anything.
    dem = _need(dem)
    crs, crs_assumed = _dem_crs(dem, crs)
    grid, geo = read_dem(dem, assume_crs=crs, label=str(dem))
    z = grid.at_node["topographic__elevation"]
    crs_line, crs_note = _crs_texts(geo, dem, crs_assumed)
    inputs = [("DEM", dem)]
    fails, src_cells, depth_attribute = _read_failures(
        geo,
        z,
        failures=failures,
        source_mask=source_mask,
        depth=depth,
        depth_attribute=depth_attribute,
        inputs=inputs,
    )
    obs_gdf, observed_rule = _read_observed(
        geo,
        src_cells,
        observed=observed,
        mask=observed_mask,
        dod=observed_dod,
        threshold=dod_threshold,
        inputs=inputs,
    )
    inputs += [(f"measured `{k}`", p) for k, p in measured.items()]
    measured = {k: read_aligned(p, geo, label=str(p)) for k, p in measured.items()}
    for cov in covariates:
        inputs.append((f"covariate `{cov.name}` ({cov.kind})", _need(cov.path)))
    if crs_assumed:
        description = f"{description} [{crs_note}]" if description.strip() else crs_note
    summary = _summary(
        geo,
        z,
        fails,
        from_mask=source_mask is not None,
        from_depth=depth is not None,
        observed_rule=observed_rule,
    )

    files = [
        (CONFIG_NAME, "what the loader reads"),
        (README_NAME, "this file"),
        (DEM_NAME, f"elevation (m), {geo.nrows} x {geo.ncols} cells of {geo.dx:g} m"),
        (FAILURES_NAME, f"{_count(len(fails), 'failure polygon')} (layer `failures`)"),
    ]
    with OutputFolder(out, content="area") as tmp:
        tmp = Path(tmp)
        _fill(tmp, geo, z, fails, obs_gdf, covariates, measured, attach, files)
        toml = _area_toml(
            name,
            description,
            observed=obs_gdf is not None,
            covariates=covariates,
            depth_attribute=depth_attribute,
            default_depth_m=default_depth_m,
            crs_note=crs_note,
        )
        _write_text(tmp / CONFIG_NAME, toml)
        check = load_area(tmp)  # never swap in a folder that does not load
        obs_cells = obs_n = None
        if check.observed_mask is not None:
            obs_cells, obs_n = int(check.observed_mask.sum()), len(check.observed)
            summary.append(f"observed: {_count(obs_n, 'polygon')}, {obs_cells} cells")
        readme = _readme(
            name,
            description,
            command=command,
            notes=list(notes),
            crs_line=crs_line,
            inputs=inputs,
            files=files,
            summary=summary,
        )
        _write_text(tmp / README_NAME, readme)
        written = sorted(
            p.relative_to(tmp).as_posix() for p in tmp.rglob("*") if p.is_file()
        )
    return ImportReport(
        folder=out,
        geo=geo,
        crs_assumed=crs_assumed,
        failures=fails,
        observed_cells=obs_cells,
        observed_polygons=obs_n,
        files=written,
    )
