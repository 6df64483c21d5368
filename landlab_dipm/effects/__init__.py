"""Effects: physics the baseline DIPM lacks, applied between kernel steps.

:class:`Effect` is the base class; the built-ins are
:class:`LandcoverRoughness` (Manning's n by land-cover class),
:class:`WaterUptake` (water content over wet ground lowers ``i_cr``) and
:class:`BedEntrainment` (volume grows with speed over erodible soil). Effects
are named on command lines and in reports as ``NAME[:param=value,...]``
(:func:`make_effect`, :func:`effect_to_spec`). Every effect describes how a
diagnosis proposes it (its ``strength``, ``levels``, ``lengthens``,
``covariate_kinds``, ``screen`` and :meth:`Effect.candidate_forms`);
:func:`candidate_classes` lists those that declare a strength.
"""

from .base import Effect, candidate_classes, forget_candidate
from .bed_entrainment import BedEntrainment
from .landcover_roughness import LandcoverRoughness
from .registry import (
    BUILTIN_EFFECTS,
    effect_to_spec,
    load_effect_class,
    make_effect,
    parse_params,
)
from .water_uptake import WaterUptake

__all__ = [
    "Effect",
    "LandcoverRoughness",
    "WaterUptake",
    "BedEntrainment",
    "BUILTIN_EFFECTS",
    "candidate_classes",
    "forget_candidate",
    "make_effect",
    "effect_to_spec",
    "load_effect_class",
    "parse_params",
]
