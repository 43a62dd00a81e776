"""Savage's A_T and exponent from synthetic data with sqrt(T) = A_T gamma_dot."""

from .synthetic import TRUE, make_deep, make_thin

from grainflow.fit import temperature


def test_A_T_and_exponent_recovered():
    thin = [make_thin(P, seed=k) for k, P in enumerate((20.0, 30.0, 40.0))]
    v = temperature.core(thin, [make_deep()], {}).values
    for key in ("A_T_P20", "A_T_P40", "A_T", "A_T_deep"):
        assert abs(v[key].value - TRUE["A_T"]) < 3 * v[key].stderr, (key, v[key])
    assert abs(v["savage_exponent"].value - 1.0) < 3 * v["savage_exponent"].stderr
