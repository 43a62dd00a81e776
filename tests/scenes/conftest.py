"""Shared fixtures: tiny compacted layers, made once per session."""

import pytest

from scenes_tiny import make_scene


@pytest.fixture(scope="session")
def thin_prep(tmp_path_factory):
    """A compacted tiny thin layer (engine checkpoint), made once per session."""
    from grainflow.scenes.run import simulate

    out = str(tmp_path_factory.mktemp("prep") / "P40_prep.npz")
    return simulate(make_scene("thin_prep"), out)


@pytest.fixture(scope="session")
def deep_prep(tmp_path_factory):
    """A compacted tiny deep layer (engine checkpoint), made once per session."""
    from grainflow.scenes.run import simulate

    out = str(tmp_path_factory.mktemp("prep") / "P10V5_prep.npz")
    return simulate(make_scene("deep_prep"), out)
