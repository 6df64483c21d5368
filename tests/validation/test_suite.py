"""The misspecified suite is what issue 18 asks of it: at least 8 effect
areas and 2 controls, on at least 2 terrains, mixed CRSs, fixed distinct
seeds, and hidden physics that is none of the built-ins and never a
candidate of a diagnosis."""

from landlab_dipm.effects import BUILTIN_EFFECTS, candidate_classes
from validation.suite import _CRS, AREAS, NAMES, truth_name


def test_the_suite_has_its_areas():
    truths = [truth_name(s) for s in AREAS.values()]
    assert sum(t is not None for t in truths) >= 8
    assert sum(t is None for t in truths) == 2
    assert len({(s["kind"], bool(s.get("river"))) for s in AREAS.values()}) >= 2
    assert len({_CRS[s["crs"]][0] for s in AREAS.values()}) >= 2
    seeds = [s["seed"] for s in AREAS.values()]
    assert len(set(seeds)) == len(seeds)


def test_the_truths_are_none_of_the_builtins():
    classes = {s["truth"][0] for s in AREAS.values() if s["truth"]}
    assert len(classes) >= 4
    for cls in classes:
        assert cls.name not in BUILTIN_EFFECTS
        assert cls not in candidate_classes()
        assert NAMES[cls.name] in BUILTIN_EFFECTS  # what a verdict should name
        cls(**{})  # the defaults are valid
