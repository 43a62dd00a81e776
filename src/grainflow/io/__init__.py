"""grainflow.io: netCDF trajectories (AMBER convention + DEM extras) and provenance.

``TrajectoryWriter`` writes crash-safe, resumable trajectories;
``open_trajectory`` and ``iter_frames`` read them back (docs/interfaces.md, section 2).
"""

from grainflow.io.provenance import code_hash, config_hash, git_commit, versions
from grainflow.io.trajectory import (
    FIELDS,
    LABELS,
    TrajectoryError,
    TrajectoryWriter,
    convert_trajectory,
    frame_contacts,
    iter_frames,
    open_trajectory,
)

__all__ = [
    "FIELDS", "LABELS", "TrajectoryError", "TrajectoryWriter", "convert_trajectory",
    "frame_contacts", "iter_frames", "open_trajectory",
    "code_hash", "config_hash", "git_commit", "versions",
]
