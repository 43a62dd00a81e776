"""Scene validation: every bad field raises ValueError naming it and the allowed range."""

import json

import pytest

from grainflow.scenes.config import validate_scene
from scenes_tiny import make_scene


@pytest.mark.parametrize("kind", ["thin_prep", "thin_ramp", "relax", "deep_prep", "deep"])
def test_valid_scenes_resolve_with_defaults(kind):
    s = validate_scene(json.dumps(make_scene(kind)))
    assert s["kind"] == kind and s["protocol"]["checkpoint_interval"] > 0
    assert "gamma_n" not in s["material"] and s["material"]["e"] == 0.92
    assert isinstance(s["geometry"]["Lx"], float)
    if kind == "deep":
        assert s["protocol"]["steady_window"] == 0.8 and "F_t" not in s["geometry"]
    if kind == "relax":
        assert s["protocol"]["pre_kick_time"] == 0.1 and s["protocol"]["format"] == "netcdf4"
    if kind == "thin_prep":
        assert s["protocol"]["place_fraction"] == 0.45  # default filled in


def test_the_workflow_scenes_validate():
    """The lead's resolved scenes (grainflow.config) pass validation unchanged."""
    import yaml

    from grainflow import config as gf

    cfg = yaml.safe_load(open("config/config.yaml"))
    preset = gf.load_preset("smoke")
    for kind in ("thin_prep", "thin_ramp", "relax"):
        validate_scene(gf.to_json(gf.thin_scene(cfg, preset, 40, kind)))
    for row in gf.read_table1("config/table1.tsv"):
        for kind in ("deep_prep", "deep"):
            validate_scene(gf.to_json(gf.deep_scene(cfg, preset, row, kind)))


def edit(base, section, **changes):
    s = make_scene(base)
    if section is None:
        s.update(changes)
    else:
        s[section].update(changes)
    return s


@pytest.mark.parametrize("scene, pattern", [
    (edit("thin_prep", None, extra=1), r"unknown keys \['extra'\]"),
    (edit("thin_prep", None, kind="thick_prep"), r"kind = 'thick_prep' is not known .*thin_prep"),
    (edit("thin_prep", None, seed=-1), r"seed = -1 out of range"),
    (edit("thin_prep", None, seed=True), r"seed = True"),
    (edit("thin_prep", "geometry", n_grains=0), r"geometry.n_grains = 0 out of range: .*1 <= value"),
    (edit("thin_prep", "geometry", n_grains=2.5), r"geometry.n_grains = 2.5: must be an integer"),
    (edit("thin_prep", "geometry", P=-40), r"geometry.P = -40 out of range: .*0.0 < value"),
    (edit("thin_prep", "geometry", polydispersity=1.0), r"polydispersity = 1.0 out of range"),
    (edit("thin_prep", "geometry", Lx=11), r"Lx = 11.0 must be a multiple of 2"),
    (edit("thin_prep", "geometry", n_grains=100), r"fill .* allowed <= 0.9"),
    (edit("thin_prep", "geometry", P_e=3), r"geometry has unknown keys \['P_e'\]"),
    (edit("thin_ramp", "geometry", P=8000),
     r"geometry.P = 8000 with k_n = 200000: the expected mean overlap P/k_n = 0.04 d .*allowed P <= 4000"),
    (edit("deep", "geometry", P_e=4000),
     r"geometry.P_e \+ the bed's weight per length \(4000 \+ .*allowed P <= 4000 .*raise k_n"),
    (edit("thin_prep", "material", gamma_n=16.7), r"exactly one of e .* and gamma_n"),
    (edit("thin_prep", "material", e=1.5), r"material.e = 1.5 out of range"),
    (edit("thin_prep", "material", clamp_fn="yes"), r"clamp_fn = 'yes': must be true or false"),
    (edit("thin_prep", "engine", integrator="leapfrog"), r"integrator = 'leapfrog' is not known .*verlet"),
    (edit("thin_prep", "engine", dt=0.0), r"engine.dt = 0.0 out of range"),
    (edit("thin_prep", "engine", threads=2), r"engine has unknown keys \['threads'\]"),
    (edit("thin_prep", "protocol", time=float("nan")), r"protocol.time = nan"),
    (edit("thin_ramp", "protocol", delta_start=0.6), r"delta_start = 0.6 exceeds delta_max"),
    (edit("thin_ramp", "protocol", sample_interval=1.0), r"sample_interval = 1.0 exceeds sample_time"),
    (edit("thin_ramp", "protocol", settle_time=1e-5), r"settle_time = 1e-05 is shorter than one time step"),
    (edit("thin_ramp", "protocol", format="hdf5"), r"format = 'hdf5' is not known"),
    (edit("relax", "protocol", kick_amplitudes=[]), r"kick_amplitudes = \[\]: must be a non-empty list"),
    (edit("relax", "protocol", kick_amplitudes=[1.0, -2.0]), r"kick_amplitudes = .* out of range"),
    (edit("deep", "geometry", drive="oscillating"), r"drive = 'oscillating' is not known"),
    (edit("deep", "geometry", F_t=100.0), r"drive = 'velocity' needs V and no F_t"),
    (edit("deep", "protocol", steady_window=3.0), r"steady_window = 3.0 exceeds max_time = 1.0"),
    (edit("deep", "protocol", window=None), r"protocol.window is missing"),
])
def test_bad_scenes_raise_value_error_naming_the_field(scene, pattern):
    with pytest.raises(ValueError, match=pattern):
        validate_scene(scene)


def test_bad_json_and_missing_sections():
    with pytest.raises(ValueError, match="not valid JSON"):
        validate_scene("{kind: thin}")
    s = make_scene("deep")
    del s["engine"]
    with pytest.raises(ValueError, match=r"lacks the keys \['engine'\]"):
        validate_scene(s)
