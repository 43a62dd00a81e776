"""Savage's A_T and exponent from synthetic data with sqrt(T) = A_T gamma_dot."""

import numpy as np

from grainflow.fit import temperature
from grainflow.fit.common import bootstrap

from .synthetic import TRUE, make_deep, make_thin


def test_A_T_and_exponent_recovered():
    thin = [make_thin(P, seed=k) for k, P in enumerate((20.0, 30.0, 40.0))]
    v = temperature.core(thin, [make_deep()], {}).values
    for key in ("A_T_P20", "A_T_P40", "A_T", "A_T_deep"):
        assert abs(v[key].value - TRUE["A_T"]) < 3 * v[key].stderr, (key, v[key])
    assert abs(v["savage_exponent"].value - 1.0) < 3 * v["savage_exponent"].stderr


def test_stated_uncertainty_is_sensible_over_many_data_sets():
    z_se, z_boot = [], []
    for seed in range(12):
        thin = [make_thin(40.0, seed=100 + seed, nb=8)]
        v = temperature.core(thin, [], {}).values["A_T"]
        z_se.append((v.value - TRUE["A_T"]) / v.stderr)
        boot, _ = bootstrap(lambda g: {"A_T": temperature.core(g[0], [], {}).values["A_T"].value},
                            [thin], n_boot=40, seed=seed)
        z_boot.append((v.value - TRUE["A_T"]) / boot["A_T"])
    for z in (np.abs(z_se), np.abs(z_boot)):
        assert np.mean(z < 2) >= 0.75          # not overconfident
        assert np.median(z) > 0.15             # not wildly conservative
