"""The misspecified held-out suite: ten synthetic areas whose hidden physics
is none of the built-ins' forms (:mod:`validation.truths`).

Eight areas hide one mechanism each (two areas a mechanism, on two
terrains), two hide nothing (controls). A second set of eight (names ending
``_2``) hides the same mechanisms set stronger, where they split an area;
the two controls serve both sets. The terrains, failures and
covariates come from :func:`landlab_dipm.synthetic.make_area`; the hidden
physics and the mapper's outline (:func:`validation.mapper.mapper_outline`)
do not. Three CRSs. The seeds were fixed when the suite was written, before
any area was made or diagnosed (issue 18); every result is reported,
failures too (``docs/discovery.md``, "The misspecified suite").

A verdict *names the mechanism* when its effect is the built-in that
stands for the same physics (:data:`NAMES`) on one of the covariates the
truth acts through (``covariates`` of each area). ``geology_index`` is the
decoy: tied to no physics in any area.
"""

from .mapper import mapper_outline
from .truths import ClassFriction, FastScour, WetRoots, WetSoftening

__all__ = ["AREAS", "DECOY", "NAMES", "SHAPE", "make_suite_area", "named"]

#: Cells, cell size (m) and failures of every area (the test matrix's size).
SHAPE = {"shape": (120, 120), "dx": 10.0, "n_failures": 20}

#: The decoy covariate.
DECOY = "geology_index"

#: Which built-in stands for each truth's physics.
NAMES = {
    "wet_softening": "water_uptake",
    "class_friction": "landcover_roughness",
    "wet_roots": "water_uptake",
    "fast_scour": "bed_entrainment",
    None: None,
}

#: JGD2011 plane zones XII and IX (lower-left corners in range), UTM 54N.
_CRS = {
    "jgd12": ("EPSG:6680", (0.0, 0.0)),
    "jgd9": ("EPSG:6677", (-32000.0, -41000.0)),
    "utm54": ("EPSG:32654", (402000.0, 3951000.0)),
}

#: The areas: terrain, seed, CRS, the truth (class, parameters) and the
#: covariates it acts through. Rates and strengths are set to what the
#: mechanism plausibly is, not to the built-ins' defaults (the scour rate is
#: 10x ``bed_entrainment``'s default E).
AREAS = {
    "soften_valley": {
        "kind": "valley",
        "seed": 301,
        "crs": "jgd12",
        "truth": (WetSoftening, {"reduction": 0.5, "low": 0.4, "high": 0.9}),
        "covariates": ("wetness",),
    },
    "soften_hills": {
        "kind": "hills",
        "river": True,
        "seed": 302,
        "crs": "utm54",
        "truth": (WetSoftening, {"reduction": 0.6, "low": 0.3, "high": 0.8}),
        "covariates": ("wetness",),
    },
    "classes_hills": {
        "kind": "hills",
        "seed": 303,
        "crs": "jgd9",
        "truth": (ClassFriction, {"factors": {1: 2.5, 2: 0.7, 3: 0.4, 4: 1.0}}),
        "covariates": ("landcover",),
    },
    "classes_valley": {
        "kind": "valley",
        "seed": 304,
        "crs": "jgd12",
        "truth": (ClassFriction, {"factors": {1: 3.0, 2: 1.5, 3: 0.5, 4: 1.0}}),
        "covariates": ("landcover",),
    },
    "roots_valley": {
        "kind": "valley",
        "seed": 305,
        "crs": "utm54",
        "truth": (WetRoots, {}),
        "covariates": ("wetness", "landcover"),
    },
    "roots_hills": {
        "kind": "hills",
        "river": True,
        "seed": 306,
        "crs": "jgd9",
        "truth": (WetRoots, {"reduction": 0.7}),
        "covariates": ("wetness", "landcover"),
    },
    "scour_hills": {
        "kind": "hills",
        "seed": 307,
        "crs": "jgd12",
        "truth": (FastScour, {"rate": 0.05, "speed": 4.0}),
        "covariates": ("soil_depth",),
    },
    "scour_valley": {
        "kind": "valley",
        "seed": 308,
        "crs": "jgd9",
        "truth": (FastScour, {"rate": 0.05, "speed": 3.0}),
        "covariates": ("soil_depth",),
    },
    # The second set (v2), added after v1's diagnoses: v1's truths cost a
    # calibrated baseline only 1.4-2.1 points (the n and i_cr calibration
    # absorbs them), within what the mapper's outlines let a fit gain by
    # chance. v2 sets the same four mechanisms where they split an area:
    # strong on some ground and absent on the rest (a sharp wet band, classes
    # far apart, scour from low speeds). Seeds and parameters were fixed
    # before any v2 area was made or diagnosed.
    "soften_valley_2": {
        "kind": "valley",
        "seed": 401,
        "crs": "jgd9",
        "truth": (WetSoftening, {"reduction": 0.85, "low": 0.45, "high": 0.65}),
        "covariates": ("wetness",),
    },
    "soften_hills_2": {
        "kind": "hills",
        "river": True,
        "seed": 402,
        "crs": "jgd12",
        "truth": (WetSoftening, {"reduction": 0.75, "low": 0.55, "high": 0.75}),
        "covariates": ("wetness",),
    },
    "classes_hills_2": {
        "kind": "hills",
        "seed": 403,
        "crs": "utm54",
        "truth": (ClassFriction, {"factors": {1: 3.0, 2: 0.5, 3: 0.3, 4: 1.0}}),
        "covariates": ("landcover",),
    },
    "classes_valley_2": {
        "kind": "valley",
        "seed": 404,
        "crs": "jgd9",
        "truth": (ClassFriction, {"factors": {1: 3.0, 2: 1.0, 3: 0.25, 4: 1.0}}),
        "covariates": ("landcover",),
    },
    "roots_valley_2": {
        "kind": "valley",
        "seed": 405,
        "crs": "jgd12",
        "truth": (
            WetRoots,
            {
                "reduction": 0.85,
                "low": 0.4,
                "high": 0.7,
                "shares": {1: 0.0, 2: 0.5, 3: 1.0, 4: 1.0},
            },
        ),
        "covariates": ("wetness", "landcover"),
    },
    "roots_hills_2": {
        "kind": "hills",
        "river": True,
        "seed": 406,
        "crs": "utm54",
        "truth": (
            WetRoots,
            {
                "reduction": 0.8,
                "low": 0.45,
                "high": 0.7,
                "shares": {1: 0.05, 2: 1.0, 3: 1.0, 4: 1.0},
            },
        ),
        "covariates": ("wetness", "landcover"),
    },
    "scour_hills_2": {
        "kind": "hills",
        "seed": 407,
        "crs": "jgd9",
        "truth": (FastScour, {"rate": 0.1, "speed": 1.0}),
        "covariates": ("soil_depth",),
    },
    "scour_valley_2": {
        "kind": "valley",
        "seed": 408,
        "crs": "utm54",
        "truth": (FastScour, {"rate": 0.2, "speed": 1.5}),
        "covariates": ("soil_depth",),
    },
    "control_hills": {
        "kind": "hills",
        "seed": 309,
        "crs": "utm54",
        "truth": None,
        "covariates": (),
    },
    "control_valley": {
        "kind": "valley",
        "seed": 310,
        "crs": "jgd12",
        "truth": None,
        "covariates": (),
    },
}


def truth_name(spec):
    """The truth's effect name of an area spec (None for a control)."""
    return None if spec["truth"] is None else spec["truth"][0].name


def make_suite_area(name, folder):
    """Write area ``name`` of :data:`AREAS` to ``folder``; returns the path."""
    from landlab_dipm.synthetic import make_area

    spec = AREAS[name]
    crs, corner = _CRS[spec["crs"]]
    effects = [] if spec["truth"] is None else [spec["truth"][0](**spec["truth"][1])]
    return make_area(
        folder,
        name=name,
        seed=spec["seed"],
        kind=spec["kind"],
        river=spec.get("river"),
        hidden_effects=effects,
        spacing=SHAPE["dx"] / 2,
        crs=crs,
        xy_of_lower_left=corner,
        description="SYNTHETIC area of the misspecified held-out suite",
        place="a held-out test area",
        observe=mapper_outline,
        command=f"python validation/run_suite.py make (area {name})",
        **SHAPE,
    )


def named(name, verdict):
    """Whether a diagnosis's ``verdict`` (diagnosis.json) names the truth
    of area ``name``: for a control, "nothing found" (no missing effect and
    no unexplained signal); else the built-in standing for its physics on
    one of its covariates.

    Examples
    --------
    >>> named("control_hills", {"missing_effect": None, "covariate": None})
    True
    >>> named("control_hills", {"missing_effect": None,
    ...                         "unexplained_signals": ["wetness"]})
    False
    >>> named("scour_hills", {"missing_effect": "bed_entrainment",
    ...                       "covariate": "soil_depth"})
    True
    >>> named("scour_hills", {"missing_effect": "water_uptake",
    ...                       "covariate": "soil_depth"})
    False
    """
    spec = AREAS[name]
    want = NAMES[truth_name(spec)]
    if want is None:
        return verdict.get("missing_effect") is None and not verdict.get(
            "unexplained_signals"
        )
    return (
        verdict.get("missing_effect") == want
        and verdict.get("covariate") in spec["covariates"]
    )
