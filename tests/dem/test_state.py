"""State construction and plate chains."""

import numpy as np
import pytest

from grainflow.dem import make_state, plate_chain


def test_make_state_fills_mass_and_inertia():
    st = make_state([0.5, 51.0, -1.0], [1, 2, 3], [0.5, 0.6, 0.45], 50.0)
    np.testing.assert_allclose(st.mass, [1.0, 1.44, 0.81])
    np.testing.assert_allclose(st.inertia, st.mass * st.radius ** 2 / 2)
    np.testing.assert_allclose(st.x, [0.5, 1.0, 49.0])  # wrapped into [0, Lx)
    assert st.body.dtype == np.int8 and st.n == 3
    copy = st.copy()
    copy.x[0] = 7.0
    assert st.x[0] == 0.5


def test_state_validation_names_fields():
    with pytest.raises(ValueError, match="radius"):
        make_state([0.0], [0.0], [-0.5], 10.0)
    with pytest.raises(ValueError, match="body"):
        make_state([0.0, 1.0], [0.0, 0.0], [0.5, 0.5], 10.0, body=np.array([0, 3]))
    with pytest.raises(ValueError, match="Lx"):
        make_state([0.0], [0.0], [0.5], -1.0)
    with pytest.raises(ValueError, match="y has 1 entries"):
        make_state([0.0, 1.0], [0.0], [0.5, 0.5], 10.0)
    with pytest.raises(ValueError, match="non-finite"):
        make_state([np.nan], [0.0], [0.5], 10.0)


def test_plate_chain_touching_grains():
    x, y, r, b = plate_chain(50.0, 3.0, 2)
    assert x.size == 25 and np.all(r == 1.0) and np.all(b == 2) and np.all(y == 3.0)
    np.testing.assert_allclose(np.diff(x), 2.0)
    assert x[0] == 1.0 and (x[0] + 50.0 - x[-1]) == pytest.approx(2.0)  # touching across the period
    with pytest.raises(ValueError, match="multiple"):
        plate_chain(51.0, 0.0, 1)
    with pytest.raises(ValueError, match="body"):
        plate_chain(50.0, 0.0, 0)
