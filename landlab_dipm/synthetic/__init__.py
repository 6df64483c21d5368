"""Procedural study areas with a hidden effect, for testing the discovery loop.

A synthetic area is made in five steps, each deterministic from its seed:

1. :func:`make_terrain`: ash-covered hills of 25-40 degree slopes, dissected
   by tributary valleys, around flat valley-floor fields; optionally a river
   along the main valley.
2. :func:`make_failures`: shallow (1-2.5 m) source polygons on the steep upper
   slopes, elongated downslope.
3. :func:`make_covariates`: land cover (1 forest, 2 grass, 3 field, 4 water),
   soil depth (m), wetness (0..1) and a decoy, ``geology_index``, structured
   in space but tied to no physics.
4. :func:`truth_run`: the DIPM with the hidden effect(s), giving the affected
   area; :func:`degrade_mask` and :func:`mask_to_polygons` turn it into what a
   human mapper would have drawn (smoothed outline, a cell of misregistration,
   holes filled).
5. :func:`make_area` writes it all as a study-area folder (``docs/area_format.md``).
   The hidden effect is named only in ``truth.json``, never in ``area.toml``.

Two-dimensional arrays here are in node order: ``a.ravel()`` is a Landlab node
field, row 0 is the southern row (the reverse of a raster's rows).

One module a step: :mod:`.terrain`, :mod:`.failures`, :mod:`.covariates`,
:mod:`.area` (the in-memory area and its truth run), :mod:`.observed` (the
mapper's outline), :mod:`.folder` (the study-area folder, written with
:func:`landlab_dipm.io.write_area`); :mod:`.common` holds the codes, kinds
and units they share. Every public name is importable from
``landlab_dipm.synthetic``.

What a hidden effect can show depends on the DIPM's physics. Deposits form
where the bed eases below ``i_cr``; Manning's ``n`` mostly sets how fast the
flow gets there, so a roughness effect moves the edges and toes of the
affected area by a cell or two only, while an effect on ``i_cr`` (water
uptake) moves whole toes. ``truth.json`` records both the truth and the
baseline scored against the observed area, so the size of the signal is known.
"""

from .area import SyntheticArea, make_synthetic_area, truth_run
from .common import (
    COVARIATE_KINDS,
    COVARIATE_UNITS,
    DEFAULT_CRS,
    LANDCOVER_CLASSES,
    TRUTH_FILE,
    smooth_random_field,
)
from .covariates import make_covariates
from .failures import make_failures
from .folder import make_area, read_truth
from .observed import degrade_mask, mask_to_polygons
from .terrain import Terrain, make_terrain

__all__ = [
    "DEFAULT_CRS",
    "LANDCOVER_CLASSES",
    "COVARIATE_KINDS",
    "COVARIATE_UNITS",
    "Terrain",
    "SyntheticArea",
    "smooth_random_field",
    "make_terrain",
    "make_failures",
    "make_covariates",
    "make_synthetic_area",
    "truth_run",
    "degrade_mask",
    "mask_to_polygons",
    "make_area",
    "read_truth",
    "TRUTH_FILE",
]
