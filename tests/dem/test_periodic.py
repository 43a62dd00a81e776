"""The periodic boundary in x: wrapping a position, the minimum image of a separation."""

import pytest

from grainflow.dem.periodic import minimum_image, wrap


@pytest.mark.parametrize("x, expected", [(3.0, 3.0), (0.0, 0.0), (10.0, 0.0), (12.5, 2.5), (-0.5, 9.5),
                                         (9.999, 9.999)])
def test_wrap_brings_a_position_into_the_period(x, expected):
    assert wrap(x, 10.0) == pytest.approx(expected, abs=1e-12)
    assert 0.0 <= wrap(x, 10.0) < 10.0


@pytest.mark.parametrize("dx, expected", [(6.0, -4.0), (-6.0, 4.0), (4.0, 4.0), (-4.0, -4.0), (5.0, 5.0),
                                          (-5.0, -5.0), (14.0, 4.0), (0.0, 0.0)])
def test_minimum_image_is_the_nearest_copy(dx, expected):
    """The nearest image of a separation; exactly half a period is left as it is."""
    assert minimum_image(dx, 10.0) == expected
