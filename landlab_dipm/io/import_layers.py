"""The importer's failures and observed area: polygons, cells, depths, summary.

Failures come from a polygon layer or a source-mask grid (one (Multi)Polygon
per 8-connected patch); a depth grid gives each failure ``depth_m`` (mean
|depth|) and ``volume_m3`` over its cells (cell centres inside the polygon,
the loader's rule). The observed area comes from a polygon layer or from
grids (an observed mask and/or a DEM of difference) united with the source
cells.
"""

import warnings
from pathlib import Path

import numpy as np

from .errors import AreaError
from .import_inputs import _set_cells, read_aligned
from .import_readme import _count
from .polygonize import mask_to_polygons
from .vectors import nodes_under, read_polygons

__all__ = []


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


def _read_failures(geo, z, *, failures, source_mask, depth, depth_attribute, inputs):
    """Failure polygons, their cells, the source cells and the depth column."""
    if source_mask is not None:
        label = str(source_mask)
        src_cells = _set_cells(read_aligned(source_mask, geo, label=label))
        inputs.append(("source mask", Path(source_mask)))
        if not src_cells.any():
            raise AreaError(label, "has no source cells (data and not 0)")
        fails = mask_to_polygons(src_cells, geo, connectivity=8)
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
    gdf = mask_to_polygons(cells, geo, connectivity=8)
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
