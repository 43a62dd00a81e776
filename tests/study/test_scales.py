"""Every preset's study scale is complete and its scenes pass the scenes package's checks."""

import pytest

from grainflow.scenes.config import validate_scene
from grainflow.study import KNOBS, SCALES, pipeline, scale
from grainflow.study.deep_length import deep_scenes

from test_knobs import PARAMS

PRESETS = ("tiny", "smoke", "quick", "paper")


@pytest.mark.parametrize("preset", PRESETS)
def test_every_knob_has_a_scale(preset):
    assert set(SCALES[preset]) == set(KNOBS)
    ratios = scale(preset, "timestep")["ratios"]
    assert min(ratios) >= 10 and max(ratios) <= 200


@pytest.mark.parametrize("preset", PRESETS)
def test_thin_scenes_of_the_scale_are_valid(preset):
    engine = pipeline.engine_section(PARAMS["engine"])
    mat = PARAMS["material"]["thin"]
    thins = [scale(preset, k)["thin"] for k in ("window", "size", "protocol")]
    probes = [scale(preset, "timestep")["probe"], scale(preset, "contact_model")["probe"]]
    for t in thins:
        g = pipeline.thin_geometry(t["n_grains"], t["Lx"], t["Ly"], t["P"], 0.2)
        validate_scene(pipeline.thin_scene("thin_prep", g, mat, engine,
                                           pipeline.prep_protocol(t["prep_time"]), 1))
        validate_scene(pipeline.thin_scene("thin_ramp", g, mat, engine, pipeline.ramp_protocol(t), 1))
    for p in probes:
        g = pipeline.thin_geometry(p["n_grains"], p["Lx"], p["Ly"], p["P"], 0.2)
        validate_scene(pipeline.thin_scene("thin_ramp", g, mat, engine, pipeline.probe_protocol(p), 1))
    for Lx in scale(preset, "size")["Lxs"]:
        h = scale(preset, "size")["thin"]["Ly"]
        g = pipeline.thin_geometry(int(round(Lx * h)), Lx, h, 40.0, 0.2)
        validate_scene(pipeline.thin_scene("thin_prep", g, mat, engine, pipeline.prep_protocol(1.0), 1))


@pytest.mark.parametrize("preset", PRESETS)
def test_deep_scenes_of_the_scale_are_valid(preset):
    prep, run = deep_scenes(dict(PARAMS, preset=preset), scale(preset, "deep_length"))
    validate_scene(prep)
    validate_scene(run)


def test_unknown_preset_and_knob_are_refused():
    with pytest.raises(ValueError, match="preset"):
        scale("huge", "skin")
    with pytest.raises(ValueError, match="knob"):
        scale("smoke", "colour")
