"""Files in and out: study areas, DEMs, vectors, covariates, QGIS-ready outputs.

Bad input raises :class:`AreaError` (a ``ValueError``) whose one-line message
names the file and the problem.
"""

from .area import Area, default_samples_dir, load_area
from .area_writer import write_area
from .config import AreaConfig, CovariateSpec, load_config, resolve_area
from .errors import AreaError
from .fggml import fggml_to_geotiff, parse_fggml, read_fggml
from .polygonize import mask_to_polygons
from .raster import RasterGeo, read_dem, read_raster_on, utm_crs_for
from .styles import write_qml
from .vectors import nodes_under, rasterize_polygons, read_polygons
from .writers import (
    OutputFolder,
    atomic_path,
    write_geopackage,
    write_geotiff,
)

__all__ = [
    "Area",
    "AreaConfig",
    "AreaError",
    "CovariateSpec",
    "OutputFolder",
    "RasterGeo",
    "atomic_path",
    "default_samples_dir",
    "fggml_to_geotiff",
    "load_area",
    "load_config",
    "mask_to_polygons",
    "nodes_under",
    "parse_fggml",
    "rasterize_polygons",
    "read_dem",
    "read_fggml",
    "read_polygons",
    "read_raster_on",
    "resolve_area",
    "utm_crs_for",
    "write_area",
    "write_geopackage",
    "write_geotiff",
    "write_qml",
]
