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

The inputs are read and checked in :mod:`.import_inputs`, the failures and
the observed area made in :mod:`.import_layers`, the README written by
:mod:`.import_readme`, ``area.toml`` and the standard files by
:func:`~landlab_dipm.io.area_writer.write_area`.
"""

import math
import shutil
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import rasterio
import rasterio.shutil
from rasterio.errors import CRSError, RasterioError

from .area import load_area
from .area_writer import DEM_NAME, FAILURES_NAME, OBSERVED_NAME, write_area
from .config import CONFIG_NAME
from .errors import AreaError
from .import_inputs import (
    _KEY,
    CovariateInput,
    _crs_name,
    _crs_texts,
    _dem_crs,
    _need,
    _read_crs,
    parse_covariate,
    parse_named_path,
    read_aligned,
)
from .import_layers import _read_failures, _read_observed, _summary
from .import_readme import _count, _readme
from .raster import read_dem
from .writers import OutputFolder, atomic_path, write_geotiff

__all__ = [
    "CovariateInput",
    "ImportReport",
    "make_area",
    "parse_covariate",
    "parse_named_path",
    "read_aligned",
]

README_NAME = "README.md"
#: No-data value of the DEM and the measured grids written.
NODATA = -9999.0
_RESERVED = {
    CONFIG_NAME,
    DEM_NAME,
    FAILURES_NAME,
    OBSERVED_NAME,
    README_NAME,
    "covariates",
    "measured",
}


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


def _write_geotiff_nan(path, values, geo, description):
    write_geotiff(
        path,
        np.where(np.isfinite(values), values, NODATA),
        geo,
        dtype="float32",
        nodata=NODATA,
        description=description,
    )


def _fill(tmp, geo, obs_gdf, covariates, measured, attach, files):
    """Write the covariates, measured grids and attached files into the
    temporary folder; list them (and the observed area) in ``files``."""
    if obs_gdf is not None:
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
        _fill(tmp, geo, obs_gdf, covariates, measured, attach, files)
        write_area(
            tmp,
            name=name,
            description=description,
            geo=geo,
            dem=z,
            dem_nodata=NODATA,
            failures=fails,
            observed=obs_gdf,
            covariates={c.name: {"kind": c.kind} for c in covariates},
            depth_attribute=depth_attribute,
            default_depth_m=default_depth_m,
            comments=[
                "Written by pipelines/make_area.py (landlab_dipm.io.importer).",
                *([crs_note] if crs_note else []),
            ],
        )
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
