"""Write a study-area folder's standard files (:func:`write_area`).

The one writer of the format of ``docs/area_format.md``, used by the importer
(``dipm make-area``, :mod:`landlab_dipm.io.importer`) and by the synthetic
areas (:func:`landlab_dipm.synthetic.make_area`): ``area.toml`` (written
with ``tomli_w``), and the DEM, failures and observed area when given.
Covariate files are the caller's (copied or written with their colour
tables); ``area.toml`` names them as ``covariates/<name>.tif``.
"""

from pathlib import Path

import numpy as np
import tomli_w

from .config import CONFIG_NAME
from .writers import atomic_path, write_geopackage, write_geotiff

__all__ = [
    "DEM_NAME",
    "FAILURES_NAME",
    "OBSERVED_NAME",
    "area_toml",
    "write_area",
]

DEM_NAME = "dem.tif"
FAILURES_NAME = "failures.gpkg"
OBSERVED_NAME = "observed.gpkg"


def area_toml(
    name,
    description="",
    *,
    observed=True,
    covariates=None,
    depth_attribute=None,
    default_depth_m=None,
    comments=(),
):
    """The text of an ``area.toml``.

    Parameters
    ----------
    name, description : str
    observed : bool
        Name ``observed.gpkg`` in ``[inputs]``.
    covariates : dict of str to dict, optional
        ``{name: table}``: each table (``kind``, and ``units`` or
        ``classes`` when known) becomes ``[covariates.<name>]``; the file is
        ``covariates/<name>.tif``.
    depth_attribute : str, optional
    default_depth_m : float, optional
        The ``[failures]`` table, when either is given.
    comments : sequence of str
        Lines written first, as TOML comments.

    Examples
    --------
    >>> import tomllib
    >>> text = area_toml("demo", covariates={"wet": {"kind": "continuous"}},
    ...                  comments=["made by hand"])
    >>> text.splitlines()[0]
    '# made by hand'
    >>> cfg = tomllib.loads(text)
    >>> cfg["inputs"]["covariates"], cfg["covariates"]["wet"]["kind"]
    ({'wet': 'covariates/wet.tif'}, 'continuous')
    """
    covariates = dict(covariates or {})
    inputs = {"dem": DEM_NAME, "failures": FAILURES_NAME}
    if observed:
        inputs["observed"] = OBSERVED_NAME
    if covariates:
        inputs["covariates"] = {c: f"covariates/{c}.tif" for c in covariates}
    doc = {"name": str(name), "description": str(description), "inputs": inputs}
    if covariates:
        doc["covariates"] = {c: _table(t) for c, t in covariates.items()}
    table = {}
    if depth_attribute is not None:
        table["depth_attribute"] = str(depth_attribute)
    if default_depth_m is not None:
        table["default_depth_m"] = float(default_depth_m)
    if table:
        doc["failures"] = table
    head = "".join(f"# {line}\n" for line in comments)
    return head + tomli_w.dumps(doc)


def _table(table):
    """A covariate table with TOML keys (class codes as strings)."""
    out = {k: v for k, v in table.items() if v is not None}
    if "classes" in out:
        out["classes"] = {str(k): str(v) for k, v in out["classes"].items()}
    return out


def write_area(
    folder,
    *,
    name,
    description="",
    geo=None,
    dem=None,
    dem_description="elevation (m)",
    dem_nodata=None,
    failures=None,
    observed=None,
    covariates=None,
    depth_attribute=None,
    default_depth_m=None,
    comments=(),
):
    """Write ``area.toml`` and the DEM, failures and observed area given.

    Each file is written atomically; the caller fills a temporary folder
    (:class:`~landlab_dipm.io.writers.OutputFolder`) and writes the
    covariate files it names.

    Parameters
    ----------
    folder : path-like
        An existing folder.
    name, description : str
    geo : RasterGeo, optional
        The DEM grid; needed with ``dem``.
    dem : ndarray, optional
        Elevation at node, written as float32 ``dem.tif``.
    dem_description : str
        Band description of ``dem.tif``.
    dem_nodata : float, optional
        No-data value of ``dem.tif``: NaN elevations are written as it. None
        writes no no-data value.
    failures, observed : geopandas.GeoDataFrame, optional
        Layers ``failures`` of ``failures.gpkg`` and ``observed`` of
        ``observed.gpkg``. ``area.toml`` names ``observed.gpkg`` only when
        ``observed`` is given.
    covariates, depth_attribute, default_depth_m, comments
        See :func:`area_toml`.

    Returns
    -------
    pathlib.Path
        The path of ``area.toml``.

    Examples
    --------
    >>> import tempfile, tomllib, pathlib
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     path = write_area(tmp, name="demo", depth_attribute="depth_m")
    ...     cfg = tomllib.loads(path.read_text())
    >>> cfg["failures"], "observed" in cfg["inputs"]
    ({'depth_attribute': 'depth_m'}, False)
    """
    folder = Path(folder)
    if dem is not None:
        if geo is None:
            raise ValueError("write_area: dem needs geo (the DEM grid)")
        values = np.asarray(dem)
        if dem_nodata is not None:
            values = np.where(np.isfinite(values), values, dem_nodata)
        write_geotiff(
            folder / DEM_NAME,
            values,
            geo,
            dtype="float32",
            nodata=dem_nodata,
            description=dem_description,
        )
    if failures is not None:
        write_geopackage(folder / FAILURES_NAME, {"failures": failures})
    if observed is not None:
        write_geopackage(folder / OBSERVED_NAME, {"observed": observed})
    text = area_toml(
        name,
        description,
        observed=observed is not None,
        covariates=covariates,
        depth_attribute=depth_attribute,
        default_depth_m=default_depth_m,
        comments=comments,
    )
    path = folder / CONFIG_NAME
    with atomic_path(path) as part:
        part.write_text(text, encoding="utf-8")
    return path
