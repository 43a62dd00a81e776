"""warm_cache compiles (or loads) every kernel and leaves nothing behind."""

import numpy as np

from grainflow.dem import warm_cache
from grainflow.dem.warm import tiny_sheared_bed


def test_tiny_bed_is_valid():
    state, plates = tiny_sheared_bed()
    assert set(np.unique(state.body)) == {0, 1, 2} and set(plates) == {1, 2}
    assert np.all(state.radius[state.body == 0] <= 0.5)


def test_warm_cache_runs(capsys):
    seconds = warm_cache(verbose=True)
    assert seconds > 0
    assert "kernels ready" in capsys.readouterr().err
