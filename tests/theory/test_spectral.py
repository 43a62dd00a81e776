"""Cosine pseudo-spectral tools: exact on cosine modes, spectral on smooth fields."""

import numpy as np
import pytest

from grainflow.theory import spectral as sp


def test_coefficients_of_a_cosine_mode_and_evaluation():
    H, N = 7.0, 16
    y = sp.cosine_grid(H, N)
    f = 2.0 + 0.5 * np.cos(3 * np.pi * y / H)
    a = sp.coefficients(f)
    expected = np.zeros(N)
    expected[0], expected[3] = 2.0, 0.5
    np.testing.assert_allclose(a, expected, atol=1e-13)
    yy = np.linspace(0, H, 33)
    np.testing.assert_allclose(sp.evaluate(a, yy, H), 2.0 + 0.5 * np.cos(3 * np.pi * yy / H), atol=1e-13)
    np.testing.assert_allclose(sp.inverse(sp.forward(f)), f, atol=1e-13)


def test_integral_and_second_derivative_exact_on_modes():
    H, N = 3.0, 12
    y = sp.cosine_grid(H, N)
    k = 2 * np.pi / H
    f = 1.5 + np.cos(k * y)
    yy = np.linspace(0, H, 20)
    np.testing.assert_allclose(sp.integrate(sp.coefficients(f), yy, H), 1.5 * yy + np.sin(k * yy) / k, atol=1e-12)
    np.testing.assert_allclose(sp.second_derivative(f, H), -k * k * np.cos(k * y), atol=1e-10)


def test_spectral_accuracy_on_a_smooth_even_field():
    # f = exp(cos(pi y/H)) is smooth with zero slope at both ends: error falls geometrically
    H = 2.0
    errs = []
    for N in (4, 8, 16):
        a = sp.coefficients(np.exp(np.cos(np.pi * sp.cosine_grid(H, N) / H)))
        yy = np.linspace(0, H, 101)
        errs.append(np.max(np.abs(sp.evaluate(a, yy, H) - np.exp(np.cos(np.pi * yy / H)))))
    assert errs[2] < 1e-12 and errs[1] < 1e-5 and errs[0] > 1e-4


def test_bad_grid_rejected():
    with pytest.raises(ValueError, match="H = -1"):
        sp.cosine_grid(-1, 8)
    with pytest.raises(ValueError, match="modes"):
        sp.cosine_grid(1, 1)
