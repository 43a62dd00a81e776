"""Material: analytic collision time and restitution, config parsing, refusals."""

import math

import pytest

from grainflow.dem import Material, material_from_config


def test_spec_numbers():
    mat = Material(k_n=2e5, gamma_n=16.7, mu=0.5)
    assert mat.collision_time(0.5) == pytest.approx(4.97e-3, rel=1e-3)
    assert mat.restitution(0.5) == pytest.approx(0.92, abs=1e-3)
    assert mat.k_t == pytest.approx(2e5 / 3)


@pytest.mark.parametrize("e", [0.1, 0.5, 0.82, 0.92, 0.999])
def test_from_restitution_roundtrip(e):
    mat = Material.from_restitution(e, 0.3)
    assert mat.restitution(0.5) == pytest.approx(e, rel=1e-12)


def test_deep_set_gamma():
    """e = 0.82 needs gamma_n ~ 39.8 at m_e = 1/2 (SPEC.md section 3)."""
    assert Material.from_restitution(0.82, 0.3).gamma_n == pytest.approx(39.8, abs=0.1)


def test_elastic_limit():
    mat = Material.from_restitution(1.0, 0.0)
    assert mat.gamma_n == 0.0 and mat.restitution() == 1.0


def test_overdamped_refused_with_numbers():
    with pytest.raises(ValueError, match=r"gamma_n = 700.*k_n/m_e = 400000"):
        Material(k_n=2e5, gamma_n=700.0)
    with pytest.raises(ValueError, match="overdamped"):
        Material(k_n=2e5, gamma_n=100.0).collision_time(m_e=50.0)


@pytest.mark.parametrize("field, value", [("k_n", 0.0), ("mu", -0.1), ("gamma_n", -1.0),
                                          ("kt_over_kn", float("nan"))])
def test_bad_values_name_the_field(field, value):
    with pytest.raises(ValueError, match=field):
        Material(**{field: value})


def test_restitution_out_of_range():
    for e in (0.0, 1.5, -0.2):
        with pytest.raises(ValueError, match="e = "):
            Material.from_restitution(e, 0.3)


def test_material_from_config():
    a = material_from_config({"mu": 0.3, "e": 0.82, "k_n": 2e5, "kt_over_kn": 1 / 3})
    assert a.restitution() == pytest.approx(0.82)
    b = material_from_config({"mu": 0.5, "gamma_n": 16.7, "clamp_fn": False})
    assert b.gamma_n == 16.7 and not b.clamp_fn and b.mu == 0.5
    assert material_from_config(b.to_dict()) == b
    with pytest.raises(ValueError, match="exactly one"):
        material_from_config({"mu": 0.3, "e": 0.8, "gamma_n": 16.7})
    with pytest.raises(ValueError, match="exactly one"):
        material_from_config({"mu": 0.3})
    with pytest.raises(ValueError, match="unknown keys"):
        material_from_config({"mu": 0.3, "e": 0.8, "hertz": True})
    with pytest.raises(ValueError, match="'mu'"):
        material_from_config({"e": 0.8})
    assert math.isfinite(a.collision_time())
