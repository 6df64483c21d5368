r"""Hidden physics of the misspecified suite, written apart from the built-ins.

Each class here is the *truth* of some areas of the held-out suite
(:mod:`validation.suite`): physics the baseline DIPM lacks, in a functional
form that none of the built-in effects (``landlab_dipm.effects``) has, so
that a diagnosis can only approximate it. None declares a ``strength``: they
are never proposed as candidates, and nothing in the package imports them.
They use only the extension point (:class:`landlab_dipm.effects.Effect`) and
the grid fields of the covariates.

======================  ==============================  =========================
truth                   form                            nearest built-in
======================  ==============================  =========================
:class:`WetSoftening`   ``tan i_cr`` falls on a linear  ``water_uptake``: a step
                        ramp of wetness, at once        at a threshold, with an
                                                        uptake rate in time
:class:`ClassFriction`  Manning's ``n`` times a factor  ``landcover_roughness``:
                        for *every* class               one factor on chosen
                                                        classes
:class:`WetRoots`       wet ground softens (ramp), but  two layers, per-class
                        roots hold it where forested    strength: none
:class:`FastScour`      scour above a speed, rate with  ``bed_entrainment``: no
                        the excess speed, momentum      threshold in speed
                        kept (the soil joins at rest)   that matters, momentum
                                                        not conserved
======================  ==============================  =========================
"""

import numpy as np

from landlab_dipm.effects import Effect
from landlab_dipm.effects.landcover_roughness import at_particles, covariate_field

__all__ = ["ClassFriction", "FastScour", "WetRoots", "WetSoftening", "ramp"]


def ramp(values, low, high):
    """0 below ``low``, 1 above ``high``, linear between; NaN counts as 0.

    Examples
    --------
    >>> ramp(np.array([0.2, 0.4, 0.65, 0.9, 1.0, np.nan]), 0.4, 0.9).tolist()
    [0.0, 0.0, 0.5, 1.0, 1.0, 0.0]
    """
    v = np.nan_to_num(np.asarray(values, dtype=float), nan=-np.inf)
    return np.clip((v - low) / (high - low), 0.0, 1.0)


def _layer(grid, name):
    """Covariate ``name`` at node, as float."""
    return np.asarray(grid.at_node[covariate_field(name)], dtype=float)


class WetSoftening(Effect):
    r"""Wet ground lowers the critical angle on a ramp of wetness, at once.

    .. math::
        \tan i_{cr} = \tan i_{cr,0} \, \left(1 - r \,
        \mathrm{ramp}(w;\ w_{lo}, w_{hi})\right)

    under each column, from the ``wetness`` layer ``w`` (0-1), with the
    ``reduction`` ``r``; no uptake time: a column on wet ground is weak at
    once, and strong again on dry ground.
    """

    name = "wet_softening"

    @classmethod
    def default_params(cls):
        return {"covariate": "wetness", "reduction": 0.5, "low": 0.4, "high": 0.9}

    def __init__(self, **params):
        super().__init__(**params)
        self.requires = (covariate_field(self.params["covariate"]),)

    def setup(self, grid, particles):
        particles.add_array("tan_icr_dry")[:] = particles.tan_icr
        p = self.params
        self._factor = 1.0 - p["reduction"] * ramp(
            _layer(grid, p["covariate"]), p["low"], p["high"]
        )

    def update(self, grid, particles, dt):
        particles.tan_icr[:] = particles.tan_icr_dry * at_particles(
            self._factor, particles.node, 1.0
        )


class ClassFriction(Effect):
    """Manning's ``n`` times a factor for every land-cover class.

    ``factors`` maps each class code of the ``landcover`` layer to the
    multiplier of the column's own ``n`` over it (classes not listed: 1).
    """

    name = "class_friction"

    @classmethod
    def default_params(cls):
        return {"covariate": "landcover", "factors": {1: 2.5, 2: 0.7, 3: 0.4, 4: 1.0}}

    def __init__(self, **params):
        super().__init__(**params)
        self.requires = (covariate_field(self.params["covariate"]),)
        self.params["factors"] = {
            int(k): float(v) for k, v in dict(self.params["factors"]).items()
        }

    def setup(self, grid, particles):
        particles.add_array("n_own")[:] = particles.manning_n
        codes = np.rint(np.nan_to_num(_layer(grid, self.params["covariate"]), nan=0))
        factor = np.ones(codes.shape)
        for code, f in self.params["factors"].items():
            factor[codes == code] = f
        self._factor = factor

    def update(self, grid, particles, dt):
        particles.manning_n[:] = particles.n_own * at_particles(
            self._factor, particles.node, 1.0
        )


class WetRoots(Effect):
    r"""Wet ground softens, except where roots hold it: two layers at once.

    .. math::
        \tan i_{cr} = \tan i_{cr,0} \, \left(1 - r \, s_c \,
        \mathrm{ramp}(w;\ w_{lo}, w_{hi})\right)

    with the wetness ``w`` and, per land-cover class ``c``, the share
    ``s_c`` of the softening that acts (``shares``: roots in forest keep most
    of the strength, bare fields none of it; classes not listed: 1).
    """

    name = "wet_roots"

    @classmethod
    def default_params(cls):
        return {
            "wetness": "wetness",
            "landcover": "landcover",
            "reduction": 0.6,
            "low": 0.3,
            "high": 0.8,
            "shares": {1: 0.15, 2: 0.6, 3: 1.0, 4: 1.0},
        }

    def __init__(self, **params):
        super().__init__(**params)
        p = self.params
        self.requires = (covariate_field(p["wetness"]), covariate_field(p["landcover"]))
        p["shares"] = {int(k): float(v) for k, v in dict(p["shares"]).items()}

    def setup(self, grid, particles):
        particles.add_array("tan_icr_dry")[:] = particles.tan_icr
        p = self.params
        codes = np.rint(np.nan_to_num(_layer(grid, p["landcover"]), nan=0))
        share = np.ones(codes.shape)
        for code, s in p["shares"].items():
            share[codes == code] = s
        wet = ramp(_layer(grid, p["wetness"]), p["low"], p["high"])
        self._factor = 1.0 - p["reduction"] * share * wet

    def update(self, grid, particles, dt):
        particles.tan_icr[:] = particles.tan_icr_dry * at_particles(
            self._factor, particles.node, 1.0
        )


class FastScour(Effect):
    r"""Fast columns scour the soil, and the soil joins them at rest.

    A column faster than ``speed`` over erodible soil takes up

    .. math:: \Delta V = E \, (\lVert v \rVert - u_c) \, (V / h) \, \Delta t

    (``E``: ``rate``, per metre of excess travel; ``u_c``: ``speed``), at most
    what the node holds (``soil_depth`` times the cell area, shared in
    proportion to the demands). The soil is at rest when it joins, so the
    column's momentum is kept: ``v <- v V / (V + dV)``, and its height scale
    ``h0`` grows with its volume.
    """

    name = "fast_scour"
    #: Only columns faster than ``speed`` scour.
    changes_at_rest = ()

    @classmethod
    def default_params(cls):
        return {"covariate": "soil_depth", "rate": 0.05, "speed": 4.0}

    def __init__(self, **params):
        super().__init__(**params)
        self.requires = (covariate_field(self.params["covariate"]),)
        self.scoured = 0.0

    def setup(self, grid, particles):
        soil = _layer(grid, self.params["covariate"])
        self._soil = np.where(np.isfinite(soil), np.maximum(soil, 0.0), 0.0)
        self.scoured = 0.0

    def update(self, grid, particles, dt):
        p = self.params
        speed = np.hypot(particles.vx, particles.vy)
        fast = np.flatnonzero(
            particles.active & (particles.node >= 0) & (speed > p["speed"])
        )
        if fast.size == 0:
            return
        node = particles.node[fast]
        vol = particles.volume[fast]
        h = np.where(particles.h[fast] > 0, particles.h[fast], particles.h0[fast])
        want = p["rate"] * (speed[fast] - p["speed"]) * (vol / h) * dt
        cell = float(grid.dx) ** 2
        asked = np.bincount(node, weights=want, minlength=self._soil.size)
        held = self._soil * cell
        share = np.divide(held, asked, out=np.ones_like(held), where=asked > held)
        got = want * np.minimum(share, 1.0)[node]
        self._soil -= np.bincount(node, weights=got, minlength=self._soil.size) / cell
        np.maximum(self._soil, 0.0, out=self._soil)
        keep = vol / (vol + got)
        particles.vx[fast] *= keep
        particles.vy[fast] *= keep
        particles.volume[fast] = vol + got
        particles.h0[fast] /= keep
        self.scoured += float(got.sum())
