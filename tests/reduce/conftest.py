"""Synthetic trajectories (interfaces.md section 2) for the reduction tests.

Files are written with ``grainflow.io.TrajectoryWriter`` from plain namespaces
that look like engine samples, so the tests exercise the real file format.
"""

from types import SimpleNamespace
import pytest
from reduce_helpers import DEEP_ATTRS, frame, write_trajectory, square_lattice, plate_layer  # noqa: F401


@pytest.fixture
def synth():
    """The helpers of this module, for tests."""
    return SimpleNamespace(frame=frame, write=write_trajectory, lattice=square_lattice,
                           plate_layer=plate_layer, deep_attrs=DEEP_ATTRS)
