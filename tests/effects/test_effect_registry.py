"""The effect registry: specs in the CLI form, and back."""

import sys
import textwrap

import pytest

from landlab_dipm.effects import (
    BUILTIN_EFFECTS,
    BedEntrainment,
    Effect,
    LandcoverRoughness,
    WaterUptake,
    effect_to_spec,
    make_effect,
    parse_params,
)


def test_builtins_by_name():
    assert BUILTIN_EFFECTS == {
        "landcover_roughness": LandcoverRoughness,
        "water_uptake": WaterUptake,
        "bed_entrainment": BedEntrainment,
    }
    for name, cls in BUILTIN_EFFECTS.items():
        effect = make_effect(name)
        assert type(effect) is cls and effect.params == cls().params
        assert effect.requires[0].startswith("covariate__")
        assert set(cls.param_bounds) <= set(cls.default_params())


def test_values_are_typed():
    assert parse_params(" a=1, b=2.5,c=true,d=none,e=text,f=1|2,g=3:0.5 ") == {
        "a": 1,
        "b": 2.5,
        "c": True,
        "d": None,
        "e": "text",
        "f": [1, 2],
        "g": {3: 0.5},
    }
    effect = make_effect("landcover_roughness:classes=1|2,factor=3,n_by_class=4:0.02")
    assert effect.params == {
        "covariate": "landcover",
        "classes": (1, 2),
        "factor": 3.0,
        "factor_by_class": None,
        "n_by_class": {4: 0.02},
    }
    effect = make_effect("water_uptake:covariate=wetness,threshold=0.8,rate=0.1")
    assert effect.params["threshold"] == 0.8 and effect.params["wet_classes"] is None


@pytest.mark.parametrize(
    "effect",
    [
        LandcoverRoughness(classes=[1, 2], factor=1.7, n_by_class={3: 0.04}),
        LandcoverRoughness(classes=(), factor_by_class={1: 2.5, 2: 0.4, 4: 1.0}),
        WaterUptake(covariate="wetness", threshold=0.75, rate=0.3, dry_rate=0.01),
        WaterUptake(wet_classes=[4, 5], reduction=0.9),
        WaterUptake(
            covariate="wetness",
            threshold=0.7,
            hold_covariate="landcover",
            share_by_class={1: 0.33, 3: 0.0},
        ),  # fmt: skip
        BedEntrainment(covariate="regolith", E=0.002, min_speed=1.0, reset=False),
    ],
)
def test_spec_round_trip(effect):
    spec = effect_to_spec(effect)
    assert spec.startswith(effect.name + ":")
    again = make_effect(spec)
    assert type(again) is type(effect) and again.params == effect.params
    assert effect_to_spec(again) == spec


def test_unknown_name_lists_the_builtins():
    with pytest.raises(ValueError) as info:
        make_effect("vegetation:factor=2")
    message = str(info.value)
    for name in BUILTIN_EFFECTS:
        assert name in message
    with pytest.raises(ValueError, match="cannot import"):
        make_effect("no_such_module_xyz:Thing")


def test_bad_parameters_name_the_spec():
    with pytest.raises(ValueError, match="'water_uptake:rate=-1'.*rate"):
        make_effect("water_uptake:rate=-1")
    with pytest.raises(ValueError, match="unknown parameter"):
        make_effect("bed_entrainment:speed=2")
    with pytest.raises(ValueError, match="name=value"):
        make_effect("bed_entrainment:E")
    with pytest.raises(ValueError, match="twice"):
        make_effect("bed_entrainment:E=0.01,E=0.02")
    with pytest.raises(TypeError):
        make_effect(3)


def test_user_class_imported_only_when_named(tmp_path, monkeypatch):
    (tmp_path / "my_effects_pkg").mkdir()
    (tmp_path / "my_effects_pkg" / "__init__.py").write_text("")
    (tmp_path / "my_effects_pkg" / "snow.py").write_text(
        textwrap.dedent(
            """
            from landlab_dipm.effects import Effect

            class Snow(Effect):
                name = "snow"
                param_bounds = {"k": (0, 10)}

                @classmethod
                def default_params(cls):
                    return {"k": 1, "label": "wet"}

            class NotAnEffect:
                pass
            """
        )
    )
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.delitem(sys.modules, "my_effects_pkg.snow", raising=False)
    make_effect("water_uptake")
    assert "my_effects_pkg.snow" not in sys.modules
    effect = make_effect("my_effects_pkg.snow:Snow:k=2,label=dry")
    assert "my_effects_pkg.snow" in sys.modules
    assert isinstance(effect, Effect) and effect.params == {"k": 2, "label": "dry"}
    spec = effect_to_spec(effect)
    assert spec == "my_effects_pkg.snow:Snow:k=2,label=dry"
    assert make_effect(spec).params == effect.params
    with pytest.raises(ValueError, match="outside"):
        make_effect("my_effects_pkg.snow:Snow:k=20")
    with pytest.raises(ValueError, match="not an Effect subclass"):
        make_effect("my_effects_pkg.snow:NotAnEffect")
    with pytest.raises(ValueError, match="has no"):
        make_effect("my_effects_pkg.snow:Rain")


def test_an_effect_instance_passes_through():
    effect = WaterUptake()
    assert make_effect(effect) is effect
