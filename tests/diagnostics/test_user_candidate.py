"""A user's effect that describes itself becomes a candidate of the diagnosis.

The effect is defined here, in the test, not in the package: declaring a
``strength`` (with its levels, direction, covariate kinds and screen) is all
it takes for :func:`~landlab_dipm.diagnostics.candidates.propose_candidates`
to propose it, after the built-ins, whose candidates do not change.
"""

from types import SimpleNamespace

import numpy as np
import pytest

from landlab_dipm.diagnostics.candidates import propose_candidates
from landlab_dipm.effects import Effect, candidate_classes, forget_candidate
from landlab_dipm.effects.registry import make_effect


def _define():
    """Define the user's effect (which registers it) as a name of this module,
    so that its spec (``module:Class``) imports it back."""

    class StickyGround(Effect):
        """``i_cr`` rises by ``gain`` where the covariate is high (a toy)."""

        name = "sticky_ground"
        strength = "gain"
        levels = (0.1, 0.2, 0.4)
        screen = 1
        lengthens = -1
        covariate_kinds = ("continuous",)
        param_bounds = {"gain": (0.0, 1.0)}

        @classmethod
        def default_params(cls):
            return {"covariate": "wetness", "gain": 0.2}

    StickyGround.__qualname__ = "StickyGround"
    globals()["StickyGround"] = StickyGround
    return StickyGround


@pytest.fixture
def define_sticky():
    """Defines the effect when called; forgets it after the test (the other
    tests' diagnoses must not see it)."""
    made = []

    def define():
        made.append(_define())
        return made[-1]

    yield define
    for cls in made:
        forget_candidate(cls)
        assert cls not in candidate_classes()
    globals().pop("StickyGround", None)


def _evidence(n=400, seed=0):
    rng = np.random.default_rng(seed)
    fn = np.zeros(n, bool)
    fn[: n // 4] = True
    emap = SimpleNamespace(
        zone=np.ones(n, bool),
        mask=lambda k: fn if k == "FN" else (~fn if k == "FP" else np.zeros(n, bool)),
    )
    values = {
        "landcover": rng.integers(1, 4, n).astype(float),
        "wetness": rng.uniform(0.0, 1.0, n),
    }
    kinds = {"landcover": "categorical", "wetness": "continuous"}
    return emap, values, kinds


def test_a_user_effect_is_proposed_after_the_builtins(define_sticky):
    emap, values, kinds = _evidence()
    builtins = propose_candidates(emap, values, kinds)
    sticky = define_sticky()  # defining the class is all it takes
    cands = propose_candidates(emap, values, kinds)
    mine = [c for c in cands if c.effect_class is sticky]
    others = [c.label for c in cands if c.effect_class is not sticky]
    assert others == [c.label for c in builtins]
    assert cands[-1] is mine[-1]  # after the built-ins
    assert [c.covariate for c in mine] == ["wetness"]  # continuous only
    (cand,) = mine
    assert cand.levels == (0.1, 0.2, 0.4) and cand.lengthens == -1
    assert cand.screen == 1 and cand.strength_name == "gain"
    assert cand.label == "sticky_ground x wetness"


def test_its_screened_spec_builds_the_effect(define_sticky):
    sticky = define_sticky()
    emap, values, kinds = _evidence()
    (cand,) = [
        c for c in propose_candidates(emap, values, kinds) if c.effect_class is sticky
    ]
    spec = cand.spec(cand.screen)
    assert spec.split(":")[1] == "StickyGround"
    effect = make_effect(spec)
    assert type(effect) is sticky
    assert effect.params == {"covariate": "wetness", "gain": 0.2}
    assert cand.settings(2)["gain"] == 0.4


def test_the_screen_runs_at_the_declared_level(define_sticky, monkeypatch):
    """Step 4 screens each candidate at its own ``screen`` (the user's 1, the
    built-ins' the default :data:`~.candidates.SCREEN`)."""
    from landlab_dipm.diagnostics import candidate_steps
    from landlab_dipm.diagnostics.candidates import SCREEN
    from landlab_dipm.effects import BUILTIN_EFFECTS

    assert all(cls.screen == SCREEN for cls in BUILTIN_EFFECTS.values())
    sticky = define_sticky()
    emap, values, kinds = _evidence()
    cands = propose_candidates(emap, values, kinds)
    mine = next(c for c in cands if c.effect_class is sticky)
    builtin = next(c for c in cands if c.effect_class is not sticky)
    monkeypatch.setattr(
        candidate_steps, "_propose", lambda area, found: [mine, builtin]
    )
    specs = []

    class Runner:
        ran = 0

        def run(self, jobs):
            specs.extend(effects[0] for _, effects in jobs)
            return [{"accuracy_index": 0.0, "at_rest": True} for _ in jobs]

    base = SimpleNamespace(
        point={"index": (5, 5)},
        result={"parameters": {}, "simulated_time_s": 10.0, "accuracy_index": 50.0},
    )
    clock = SimpleNamespace(affordable=lambda runner: 10**9, deadline=None)
    step = candidate_steps.candidates_step(
        Runner(), None, base, None, clock, min_refine=0
    )
    assert step.refined == []
    assert {idx[0] for idx in step.screened[mine.label]} == {1}
    assert {idx[0] for idx in step.screened[builtin.label]} == {SCREEN}
    assert mine.spec(1) in specs and mine.spec(SCREEN) not in specs
    assert builtin.spec(SCREEN) in specs
