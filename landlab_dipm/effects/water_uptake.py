r"""Water uptake: columns that cross wet ground soak up water and flow further.

Each column carries a water content ``w`` in [0, 1] (per-particle array
``water``, 0 at the start). Over a wet node (``wet = 1``) it rises towards 1,
elsewhere it may dry out towards 0:

.. math::

    \frac{dw}{dt} = \begin{cases}
        r \, (1 - w) & \text{wet} \\
        -r_d \, w & \text{dry}
    \end{cases}

with the uptake ``rate`` ``r`` and the ``dry_rate`` ``r_d`` (1/s; 0 by
default: a runout lasts minutes, too short to give the water back;
``dry_rate = rate`` is the symmetric relaxation ``dw/dt = r (wet - w)``). The
step is integrated exactly, ``w <- wet + (w - wet) exp(-k dt)``, so from dry
ground onto a wet strip ``w(t) = 1 - exp(-r t)`` at any time step.

Wetter columns yield more easily: the critical deposition angle falls as

.. math:: \tan i_{cr} = \tan i_{cr,base} \, (1 - \rho_w w)

with ``reduction`` ``rho_w`` in [0, 1] and ``tan_icr_base`` the column's
value when the run starts (kept in the per-particle array ``tan_icr_base``).

Where is it wet: either a categorical covariate with ``wet_classes`` (e.g. the
land-cover class 4, water: the river) or a continuous one with ``threshold``
(``wet`` where the covariate is at least the threshold, e.g. ``wetness >= 0.8``).
Giving ``threshold`` selects the continuous form. The covariate is read at
setup; nodes without data (NaN) are dry.

On a continuous covariate ``v`` the ground may also grow wet gradually: with a
``ramp`` ``D > 0`` (in the covariate's units) the wetness of the ground is

.. math:: g(v) = \min(1, \max(0, (v - t) / D + 1/2)),

rising from 0 at ``t - D/2`` to 1 at ``t + D/2`` (``t``: the ``threshold``,
where it is half wet; ``D = 0`` is the step above). A column's water then
relaxes towards ``g``: ``w <- g + (w - g) exp(-r dt)`` where ``g > w``, and at
``r_d`` where ``g < w``.

A second, categorical covariate (``hold_covariate``, e.g. land cover) may say
how much of the softening each class lets act: with ``share_by_class``
``{c: s_c}`` a column over class ``c`` softens by ``rho_w s_c w`` (roots that
hold the wet ground: ``s_c < 1`` under forest). Classes not listed, and nodes
without data, keep the whole reduction (``s = 1``).
"""

import math

import numpy as np

from .base import Effect
from .landcover_roughness import (
    at_particles,
    by_class,
    class_codes,
    class_table,
    covariate_field,
    node_classes,
)

__all__ = ["WaterUptake"]


class WaterUptake(Effect):
    """Water content rising over wet ground, lowering ``tan(i_cr)``.

    Parameters
    ----------
    covariate : str
        Covariate read from the node field ``covariate__<name>``.
    wet_classes : int or sequence of int
        Wet classes of a categorical covariate (default 4, water). Ignored
        when ``threshold`` is given.
    threshold : float, optional
        Wet where the (continuous) covariate is ``>= threshold``.
    ramp : float
        Width ``D`` (covariate units) over which the ground grows wet around
        ``threshold``; 0: the step (default).
    rate : float
        Uptake rate ``r`` (1/s).
    reduction : float
        Relative fall of ``tan(i_cr)`` of a saturated column, in [0, 1].
    dry_rate : float
        Drying rate ``r_d`` (1/s) away from wet ground.
    hold_covariate : str, optional
        Categorical covariate whose classes hold a share of the softening.
    share_by_class : dict of int to float, optional
        Share ``s_c`` in [0, 1] of the reduction acting over class ``c`` of
        ``hold_covariate`` (1 for the others).

    Examples
    --------
    A column over the river for 10 s at ``rate = 0.1``:

    >>> import numpy as np
    >>> from landlab import RasterModelGrid
    >>> from landlab_dipm.particles import ParticleState
    >>> grid = RasterModelGrid((3, 3), xy_spacing=10.0)
    >>> _ = grid.add_field("covariate__landcover", np.repeat([3.0, 4.0, 4.0], 3))
    >>> p = ParticleState.create(np.zeros(2), np.zeros(2), np.ones(2), np.ones(2),
    ...                          manning_n=0.1, tan_icr=0.1)
    >>> effect = WaterUptake(rate=0.1, reduction=0.5)
    >>> effect.setup(grid, p)
    >>> p.node[:] = [0, 4]  # a field, the river
    >>> for _ in range(100):
    ...     effect.update(grid, p, 0.1)
    >>> [round(float(w), 4) for w in p.water]
    [0.0, 0.6321]
    >>> [round(float(t), 4) for t in p.tan_icr]
    [0.1, 0.0684]
    """

    name = "water_uptake"
    #: Water soaks into a column at rest too and softens it; its ``tan_icr``
    #: stops changing, to the bit, once its water has reached the ground's.
    changes_at_rest = ("tan_icr",)
    param_bounds = {
        "rate": (0.0, 10.0),
        "reduction": (0.0, 1.0),
        "dry_rate": (0.0, 10.0),
    }
    strength = "reduction"
    levels = (0.2, 0.35, 0.5, 0.65, 0.8)
    lengthens = 1
    covariate_kinds = ("categorical", "continuous")
    #: Uptake rate (1/s) of the candidates: fast, so that "wet" acts at once.
    candidate_rate = 0.2

    @classmethod
    def candidate_forms(cls, evidence):
        """Wet: the class whose paths go with running too short, or at or above
        the threshold read from the errors (the other thresholds, and ramps
        of :meth:`~landlab_dipm.diagnostics.candidates.CovariateEvidence.ramp_widths`
        around each, searched from there: a monotone response that holds
        the step)."""
        name, rate = evidence.name, cls.candidate_rate
        if evidence.kind == "categorical":
            wet = evidence.wettest_class()
            if wet is None:
                return []
            return [
                {
                    "fixed": {"covariate": name, "wet_classes": (wet,), "rate": rate},
                    "why": "paths over it go with running too short",
                }
            ]
        read = evidence.wet_thresholds()
        if read is None:
            return []
        cut, cuts = read
        return [
            {
                "fixed": {"covariate": name, "rate": rate},
                "why": f"wet at or above a threshold (the baseline runs "
                f"too short above {cut:g}; fitted from there), or growing wet "
                "over a ramp around it",
                "axes": (
                    tuple({"threshold": t} for t in cuts),
                    tuple({"ramp": d} for d in evidence.ramp_widths()),
                ),
                "start": (cuts.index(cut), 0),
            }
        ]

    #: Shares of the softening a class of the holding covariate may take in
    #: the two-covariate candidate (one search axis a class).
    share_levels = (0.0, 0.33, 0.67, 1.0)

    @classmethod
    def pair_forms(cls, evidence, other):
        """Wet at or above a threshold of ``evidence`` (as the one-covariate
        form), each class of ``other`` letting its own share of the
        softening act: the threshold and a share a class fitted together.
        The search starts from the threshold read from the errors, every
        share 1 except the class whose paths go with running too far (held,
        at 0.33)."""
        read = evidence.wet_thresholds()
        usable = other.usable_classes()
        if read is None or len(usable) < 2:
            return []
        cut, cuts = read
        held, _ = other.extreme_classes()
        whole = len(cls.share_levels) - 1
        return [
            {
                "fixed": {
                    "covariate": evidence.name,
                    "rate": cls.candidate_rate,
                    "hold_covariate": other.name,
                },
                "why": f"wet at or above a threshold of {evidence.name}, each "
                f"class of {other.name} holding its own share",
                "axes": (
                    tuple({"threshold": t} for t in cuts),
                    *(
                        tuple({"share_by_class": {c: v}} for v in cls.share_levels)
                        for c in usable
                    ),
                ),
                "start": (cuts.index(cut), *(whole - 2 * (c == held) for c in usable)),
            }
        ]

    @classmethod
    def default_params(cls):
        """``covariate="landcover"``, ``wet_classes=(4,)``, ``threshold=None``,
        ``ramp=0.0``, ``rate=0.05``, ``reduction=0.5``, ``dry_rate=0.0``,
        ``hold_covariate=None``, ``share_by_class=None``."""
        return {
            "covariate": "landcover",
            "wet_classes": (4,),
            "threshold": None,
            "ramp": 0.0,
            "rate": 0.05,
            "reduction": 0.5,
            "dry_rate": 0.0,
            "hold_covariate": None,
            "share_by_class": None,
        }

    def __init__(self, **params):
        super().__init__(**params)
        p = self.params
        self.requires = (covariate_field(p["covariate"]),)
        if p["threshold"] is not None:
            if "wet_classes" in params and params["wet_classes"] is not None:
                raise ValueError(
                    f"effect {self.name!r}: give either wet_classes (categorical) "
                    "or threshold (continuous), not both"
                )
            t = float(p["threshold"])
            if not math.isfinite(t):
                raise ValueError(f"effect {self.name!r}: threshold must be finite")
            p["threshold"] = t
            p["wet_classes"] = None
        else:
            p["wet_classes"] = class_codes(p["wet_classes"], "wet_classes")
            if not p["wet_classes"]:
                raise ValueError(
                    f"effect {self.name!r}: wet_classes is empty and no threshold"
                )
        for key in ("rate", "reduction", "dry_rate", "ramp"):
            p[key] = float(p[key])
        if not (math.isfinite(p["ramp"]) and p["ramp"] >= 0.0):
            raise ValueError(f"effect {self.name!r}: ramp must be >= 0")
        if p["ramp"] > 0.0 and p["threshold"] is None:
            raise ValueError(
                f"effect {self.name!r}: a ramp needs a threshold (a continuous "
                "covariate)"
            )
        p["share_by_class"] = class_table(
            p["share_by_class"],
            effect=self.name,
            key="share_by_class",
            what="share",
            need="in [0, 1]",
            ok=lambda v: 0.0 <= v <= 1.0,
        )
        if p["share_by_class"] and p["hold_covariate"] is None:
            raise ValueError(
                f"effect {self.name!r}: share_by_class needs hold_covariate "
                "(the categorical covariate whose classes they are)"
            )
        if p["hold_covariate"] is not None:
            self.requires += (covariate_field(p["hold_covariate"]),)
        self._wet_at_node = None
        self._g_at_node = None
        self._share_at_node = None

    def wet_at_node(self, grid):
        """Boolean wet mask at node from the covariate."""
        values = np.asarray(grid.at_node[self.requires[0]], dtype=float)
        if self.params["threshold"] is not None:
            with np.errstate(invalid="ignore"):
                return values >= self.params["threshold"]
        return np.isin(node_classes(values), self.params["wet_classes"])

    def wetness_at_node(self, grid):
        """The ground's wetness ``g`` in [0, 1] at node (the ramp; 0 or 1
        without one)."""
        ramp = self.params["ramp"]
        if ramp == 0.0:
            return self.wet_at_node(grid).astype(float)
        values = np.asarray(grid.at_node[self.requires[0]], dtype=float)
        g = (values - self.params["threshold"]) / ramp + 0.5
        return np.where(np.isfinite(g), np.clip(g, 0.0, 1.0), 0.0)

    def setup(self, grid, particles):
        """Add ``water`` (0) and ``tan_icr_base``; tabulate the wet nodes."""
        particles.add_array("water", 0.0)
        particles.add_array("tan_icr_base")[:] = particles.tan_icr
        self._wet_at_node = self.wet_at_node(grid)
        self._g_at_node = self.wetness_at_node(grid) if self.params["ramp"] else None
        self._share_at_node = None
        if self.params["hold_covariate"] is not None:
            codes = node_classes(grid.at_node[self.requires[1]])
            self._share_at_node = by_class(codes, self.params["share_by_class"], 1.0)

    def update(self, grid, particles, dt):
        """Advance ``water`` by ``dt`` and set ``particles.tan_icr``."""
        p = self.params
        node = particles.node
        w = particles.water
        on = node >= 0
        if self._g_at_node is None:
            wet = at_particles(self._wet_at_node, node, False)
            rising = on & wet
            drying = on & ~wet
            w[rising] = 1.0 - (1.0 - w[rising]) * math.exp(-p["rate"] * dt)
            if p["dry_rate"] > 0.0:
                w[drying] *= math.exp(-p["dry_rate"] * dt)
        else:
            g = at_particles(self._g_at_node, node, 0.0)
            up = on & (g > w)
            w[up] = g[up] + (w[up] - g[up]) * math.exp(-p["rate"] * dt)
            if p["dry_rate"] > 0.0:
                down = on & (g < w)
                w[down] = g[down] + (w[down] - g[down]) * math.exp(-p["dry_rate"] * dt)
        soften = p["reduction"] * w
        if self._share_at_node is not None:
            soften = soften * at_particles(self._share_at_node, node, 1.0)
        particles.tan_icr[:] = particles.tan_icr_base * (1.0 - soften)
