"""Profile comparison of the deep_length knob, against hand-computed values."""

import math

import numpy as np
import pytest

from grainflow.study.deep_length import compare, table1_row


def profile(y, u, rho, nu):
    n = len(y)
    return {"y": np.asarray(y, float), "u": np.asarray(u, float), "rho": np.asarray(rho, float),
            "nu": np.asarray(nu, float), "u_se": np.full(n, 0.1), "rho_se": np.full(n, 0.01)}


def test_compare_on_common_bins_inside_the_bed():
    ref = profile([0.5, 1.5, 2.5, 3.5], [0.0, 1.0, 2.0, 9.0], [1.0, 0.8, 0.6, 0.0], [0.8, 0.8, 0.8, 0.05])
    # one bin fewer at the top (not in the bed anyway), u off by 0.1 everywhere, rho by 0.02
    sub = profile([0.5, 1.5, 2.5], [0.1, 1.1, 2.1], [0.98, 0.78, 0.58], [0.8, 0.8, 0.8])
    u_dev, u_se, rho_dev, rho_se = compare(sub, ref)
    rms_u = math.sqrt((0 + 1 + 4) / 3)
    assert u_dev == pytest.approx(0.1 / rms_u)
    assert rho_dev == pytest.approx(0.02)
    assert u_se == pytest.approx(0.1 / rms_u) and rho_se == pytest.approx(0.01)
    assert compare(ref, ref)[0] == 0.0 and compare(ref, ref)[2] == 0.0


def test_table1_row_and_unknown_run():
    row = table1_row("P10V5")
    assert row["N"] == 5000 and row["P_e"] == 10
    with pytest.raises(ValueError, match="P99"):
        table1_row("P99")
