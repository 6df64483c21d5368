"""Small synthetic study areas for the diagnostics tests.

:func:`hidden_effect_area` is :func:`landlab_dipm.synthetic.make_area` at a
small shape (the particle spacing set to the model's default, half a cell, so
that the truth run and the diagnosis use the same resolution).
:func:`custom_area` makes areas whose hidden physics is none of the
built-ins (:data:`CUSTOM`). The ``obstacle`` kind: a road embankment (a
covariate ``road``, 1 on the road, 0 off it) that stops the columns reaching
it, like the road fills that acted as check dams at Mt. St. Helens in 2021;
:class:`CheckDam` is that effect, written the way a user writes one. The
``stand`` kind hides another user's rule, on a continuous covariate: dense
stands of trees (``stem_density``) raise the critical angle
(:class:`StandResistance`).
"""

import json
import math
from pathlib import Path

import numpy as np

from landlab_dipm.effects import Effect
from landlab_dipm.effects.landcover_roughness import at_particles, covariate_field


class CheckDam(Effect):
    """Columns on a road embankment stop: ``i_cr`` there is ``dam_angle``.

    A user-written effect (``module:Class``): the road is the covariate
    ``road`` (1 on the road); columns over it get ``tan(dam_angle)``, the
    others keep their own ``tan(i_cr)``. The default is a user's guess, not
    the truth run's value (:data:`CUSTOM`).
    """

    name = "check_dam"
    param_bounds = {"dam_angle": (0.0, 89.0)}

    @classmethod
    def default_params(cls):
        return {"covariate": "road", "dam_angle": 30.0}

    def __init__(self, **params):
        super().__init__(**params)
        self.requires = (covariate_field(self.params["covariate"]),)
        self.params["dam_angle"] = float(self.params["dam_angle"])

    def setup(self, grid, particles):
        particles.add_array("tan_icr_free")[:] = particles.tan_icr
        road = np.nan_to_num(np.asarray(grid.at_node[self.requires[0]], float))
        self._on_road = road > 0.5

    def update(self, grid, particles, dt):
        on = at_particles(self._on_road, particles.node, False)
        dam = math.tan(math.radians(self.params["dam_angle"]))
        particles.tan_icr[:] = np.where(on, dam, particles.tan_icr_free)


class StandResistance(Effect):
    r"""Dense stands of trees hold the flow back: ``tan(i_cr)`` rises there.

    A user-written effect (``module:Class``) on a continuous covariate
    ``stem_density`` (0-1):

    .. math::
        \tan i_{cr} = \tan i_{cr,0}
        + k \, \max\!\left(0, \frac{d - d_c}{1 - d_c}\right)

    with ``resistance`` ``k`` and ``cut`` ``d_c``; below the cut the column
    keeps its own ``tan(i_cr)``. None of the built-ins raises ``i_cr`` with a
    continuous covariate (``water_uptake`` lowers it). The defaults are a
    user's guess from the diagnosis (the model runs too far where the stands
    are dense), not the truth run's values (:data:`CUSTOM`).
    """

    name = "stand_resistance"
    param_bounds = {"resistance": (0.0, 2.0), "cut": (0.0, 0.99)}

    @classmethod
    def default_params(cls):
        return {"covariate": "stem_density", "resistance": 0.15, "cut": 0.6}

    def __init__(self, **params):
        super().__init__(**params)
        self.requires = (covariate_field(self.params["covariate"]),)
        for key in ("resistance", "cut"):
            self.params[key] = float(self.params[key])

    def setup(self, grid, particles):
        particles.add_array("tan_icr_own")[:] = particles.tan_icr
        d = np.nan_to_num(np.asarray(grid.at_node[self.requires[0]], float))
        cut = self.params["cut"]
        self._extra = self.params["resistance"] * np.clip((d - cut) / (1 - cut), 0, 1)

    def update(self, grid, particles, dt):
        extra = at_particles(self._extra, particles.node, 0.0)
        particles.tan_icr[:] = particles.tan_icr_own + extra


def hidden_effect_area(folder, *, effects, seed, shape=(64, 64), n_failures=10, **kw):
    """A synthetic area with ``effects`` hidden in its observed map."""
    from landlab_dipm.synthetic import make_area

    dx = kw.pop("dx", 10.0)
    return make_area(
        folder,
        name=Path(folder).name,
        shape=shape,
        dx=dx,
        seed=seed,
        n_failures=n_failures,
        hidden_effects=list(effects),
        spacing=dx / 2,
        description="SYNTHETIC test area",
        **kw,
    )


def _road_line(area, free, sources):
    """A road across the paths of the flows: a band about two cells wide
    along one contour, placed halfway down the flows' runouts.

    ``free`` is the affected mask of a truth run without the road, ``sources``
    the failure cells. Every deposit of ``free`` gives the elevation halfway
    between its lowest source cell and its lowest cell; the road follows the
    median of those along the contour, off the valley floor and at least two
    cells from any failure, so that about half of the flows reach it.
    """
    from scipy import ndimage

    terrain = area.terrain
    z = terrain.elevation
    floor = terrain.floor
    labels, count = ndimage.label(free | sources)
    mids = []
    for k in range(1, count + 1):
        comp = labels == k
        src = comp & sources
        if src.any() and z[comp].min() < z[src].min():
            mids.append(0.5 * (z[src].min() + z[comp].min()))
    level = float(np.median(mids))
    # cells where the contour at ``level`` passes (a cell wide), off the floor
    above = z >= level
    edge = above & ~np.roll(above, 1, 0) | above & ~np.roll(above, -1, 0)
    edge |= above & ~np.roll(above, 1, 1) | above & ~np.roll(above, -1, 1)
    # thickened so that no column slips through between diagonal cells
    cross = ndimage.generate_binary_structure(2, 1)
    road = ndimage.binary_dilation(edge, structure=cross)
    road &= ~floor & above
    road &= ~ndimage.binary_dilation(sources, structure=cross, iterations=2)
    road[[0, -1], :] = False
    road[:, [0, -1]] = False
    return road.astype(float)


def _stem_density(area, free, sources, seed):
    """Stem density (0-1, uniform over the area): a smooth random field of
    correlation length 120 m, drawn from its own random stream, so that it
    is tied to no other layer (neither land cover nor the decoy)."""
    from scipy import stats

    from landlab_dipm.synthetic import smooth_random_field

    rng = np.random.default_rng([seed, 77])
    field = smooth_random_field(area.terrain.shape, area.terrain.dx, 120.0, rng)
    return stats.norm.cdf(field)


#: Areas whose hidden effect is a user's own class: per kind, the extra
#: covariate ``(name, kind, units, make)``, the truth's effect class and its
#: parameters in the truth run.
#:
#: - ``"obstacle"``: a road (categorical) that stops the flows,
#:   :class:`CheckDam` with ``i_cr`` 45 degrees on the road;
#: - ``"stand"``: ``stem_density`` (continuous, 0-1) whose dense stands raise
#:   ``tan(i_cr)`` by up to 0.2 (:class:`StandResistance`, resistance 0.2
#:   above a density of 0.5), a rule none of the built-ins has
#:   (``water_uptake`` only lowers ``i_cr``).
CUSTOM = {
    "obstacle": (
        ("road", "categorical", None, lambda a, f, s, _: _road_line(a, f, s)),
        CheckDam,
        {"dam_angle": 45.0},
    ),
    "stand": (
        ("stem_density", "continuous", "1", _stem_density),
        StandResistance,
        {"resistance": 0.2, "cut": 0.5},
    ),
}


def custom_area(folder, *, custom, seed, shape=(64, 64), n_failures=10, dx=10.0):
    """A synthetic area with one extra covariate and a user's effect hidden.

    ``custom`` is a key of :data:`CUSTOM`: its layer ``(name, kind, units,
    make)``, where ``make(area, free, sources, seed)`` returns the covariate
    at node from the synthetic area, the affected mask of a truth run
    without the effect (``free``), the failure cells and the area's seed;
    the truth run has its effect. The observed map is degraded from the
    truth run as in :func:`landlab_dipm.synthetic.make_area`.
    """
    from landlab_dipm.io.vectors import rasterize_polygons
    from landlab_dipm.io.writers import OutputFolder, write_geopackage, write_geotiff
    from landlab_dipm.scoring import confusion
    from landlab_dipm.synthetic import (
        COVARIATE_KINDS,
        COVARIATE_UNITS,
        degrade_mask,
        make_synthetic_area,
        mask_to_polygons,
        truth_run,
    )

    layer, effect_class, truth_params = CUSTOM[custom]
    layer_name, layer_kind, layer_units, make_layer = layer
    effect = effect_class(**truth_params)
    folder = Path(folder)
    area = make_synthetic_area(shape, dx, seed=seed, n_failures=n_failures)
    terrain = area.terrain
    free = truth_run(area, spacing=dx / 2)
    sources = rasterize_polygons(area.failures, terrain.geo).reshape(terrain.shape) > 0
    values = make_layer(area, free, sources, seed)
    area.covariates[layer_name] = np.asarray(values, float)
    truth = truth_run(area, effects=[effect], spacing=dx / 2)
    observed = degrade_mask(truth, seed=seed)
    polys = mask_to_polygons(observed, terrain)

    import geopandas as gpd

    obs = gpd.GeoDataFrame(
        {"id": list(range(len(polys)))}, geometry=polys, crs=terrain.crs
    )
    obs_cells = rasterize_polygons(obs, terrain.geo) > 0
    kinds = {**COVARIATE_KINDS, layer_name: layer_kind}
    units = dict(COVARIATE_UNITS)
    if layer_units is not None:
        units[layer_name] = layer_units
    with OutputFolder(folder, content="area") as work:
        work = Path(work)
        geo = terrain.geo
        write_geotiff(work / "dem.tif", terrain.elevation.ravel(), geo, dtype="float32")
        (work / "covariates").mkdir()
        for name, values in area.covariates.items():
            write_geotiff(
                work / "covariates" / f"{name}.tif",
                values.ravel(),
                geo,
                dtype="float32",
            )
        write_geopackage(work / "failures.gpkg", {"failures": area.failures})
        write_geopackage(work / "observed.gpkg", {"observed": obs})
        lines = [
            f'name = "{folder.name}"',
            "[inputs]",
            'dem = "dem.tif"',
            'failures = "failures.gpkg"',
            'observed = "observed.gpkg"',
            "covariates = { "
            + ", ".join(f'{c} = "covariates/{c}.tif"' for c in area.covariates)
            + " }",
        ]
        for name in area.covariates:
            lines += [f"[covariates.{name}]", f'kind = "{kinds[name]}"']
            if name in units:
                lines.append(f'units = "{units[name]}"')
        lines += ["[failures]", 'depth_attribute = "depth_m"']
        (work / "area.toml").write_text("\n".join(lines) + "\n")
        from landlab_dipm.effects.registry import effect_to_spec

        record = {
            "hidden_effects": [effect_to_spec(effect)],
            "baseline_parameters": {
                "manning_n": 0.1,
                "critical_angle_deg": 6.0,
                "spacing": dx / 2,
            },
            "accuracy_truth_vs_observed": confusion(
                truth.ravel(), obs_cells.ravel()
            ).accuracy_index,
            "accuracy_free_vs_observed": confusion(
                free.ravel(), obs_cells.ravel()
            ).accuracy_index,
            f"{layer_name}_cells": int(np.sum(area.covariates[layer_name] > 0.5)),
        }
        (work / "truth.json").write_text(json.dumps(record, indent=2))
    return folder
