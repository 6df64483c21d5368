"""Error maps of diagnostics runs and the covariates set against them.

:func:`run_error_map` is the :class:`~.signals.ErrorMap` of a run;
:func:`null_maps` the error maps a mis-set parameter or a mapped outline
produce (the covariate signals' nulls); :func:`area_covariates` the
covariates of the signals, the area's and the DEM-derived ones.
"""

import numpy as np

from ..outlines import close_gaps, grow, shrink
from .runs import decode_nodes
from .signals import error_map
from .terrain import DERIVED_COVARIATES

__all__ = [
    "OUTLINE_NULLS",
    "area_covariates",
    "failure_volumes",
    "null_maps",
    "run_error_map",
]


def area_covariates(area, derived):
    """Covariates for the signals: ``(values, kinds, sources, labels)``."""
    values, kinds, sources = {}, {}, {}
    for name, v in area.covariates.items():
        values[name] = np.asarray(v, float)
        kinds[name] = area.covariate_kinds[name]
        sources[name] = "area"
    for name, kind in DERIVED_COVARIATES.items():
        if name in values:
            continue
        values[name] = derived[name]
        kinds[name] = kind
        sources[name] = "dem"
    labels = {
        name: {int(k): str(v) for k, v in spec.classes.items()}
        for name, spec in area.config.covariates.items()
        if spec.classes
    }
    return values, kinds, sources, labels


def run_error_map(area, result, observed=None):
    """:class:`~.signals.ErrorMap` of a run result (against ``observed``, a
    node mask; the area's observed mask by default)."""
    n = area.grid.number_of_nodes
    sim = np.zeros(n, bool)
    sim[decode_nodes(result["simulated"])] = True
    if observed is None:
        observed = area.observed_mask.astype(bool)
    foot = {int(k): decode_nodes(v) for k, v in result["footprints"].items()}
    z = area.grid.at_node["topographic__elevation"]
    return error_map(
        sim,
        observed,
        area.failure_ids_at_node,
        foot,
        area.geo.shape,
        dx=area.geo.dx,
        elevation=z,
        valid=np.isfinite(z),
    )


def _simulated(area, result):
    sim = np.zeros(area.grid.number_of_nodes, bool)
    sim[decode_nodes(result["simulated"])] = True
    return sim


def null_maps(area, family, best):
    """Null error maps: what a mis-set parameter and a mapped outline produce.

    The runs at the neighbours of the best point scored against the best
    run; and the best run scored against its own outline as a mapper might
    draw it (:data:`OUTLINE_NULLS`: shrunk or grown by a cell, gaps of up to
    two cells between lobes filled). Those errors lie at the margins of the
    paths and between lobes, farther from the channels and on other
    curvatures, whatever the physics.
    """
    i0, j0 = family.points[best]["index"]
    best_res = family.results[best]
    ref = _simulated(area, best_res)
    maps = []
    for point, res in zip(family.points, family.results, strict=True):
        i, j = point["index"]
        if (i, j) != (i0, j0) and abs(i - i0) + abs(j - j0) == 1:
            maps.append(run_error_map(area, res, observed=ref))
    image = ref.reshape(area.geo.shape)
    for outline in OUTLINE_NULLS.values():
        maps.append(run_error_map(area, best_res, observed=outline(image).ravel()))
    return maps


#: Outlines a mapper could draw around a simulated footprint (the null maps
#: of the covariate signals): one cell in, one cell out, gaps of up to two
#: cells filled.
OUTLINE_NULLS = {
    "shrunk by 1 cell": shrink,
    "grown by 1 cell": grow,
    "gaps of 2 cells filled": close_gaps,
}


def failure_volumes(area):
    f = area.failures
    return {
        int(k): float(a * d)
        for k, a, d in zip(f["failure_id"], f.geometry.area, f["depth_m"], strict=True)
    }
