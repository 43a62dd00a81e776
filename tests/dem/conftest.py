"""Shared builders for the engine tests."""

import pytest
from grainflow.dem import EngineSettings, Material, Simulation
from dem_helpers import two_disks, track_collision  # noqa: F401


@pytest.fixture
def material():
    return Material(k_n=2e5, gamma_n=16.7, mu=0.5)


__all__ = ["two_disks", "track_collision", "EngineSettings", "Simulation"]
