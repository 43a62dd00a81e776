"""grainflow.dem: the 2D soft-disk DEM engine (docs/interfaces.md section 1).

Polydisperse disks periodic in x, optional gravity along -y, rough plates as
translating rigid bodies, Hookean spring-dashpot contacts with Cundall-Strack
friction, velocity Verlet or Gear fifth-order integration, cell lists with a
Verlet skin, checkpoint/resume.
"""

import os

# Threads that wait at a barrier sleep instead of spinning: on a shared or
# oversubscribed machine spinning starves the thread being waited for (7x
# slower 2-thread steps measured on the 2-core dev box).  Read by the OpenMP
# runtime when Numba first starts its thread pool; an explicit setting wins.
os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")

from grainflow.dem.material import Material, material_from_config  # noqa: E402
from grainflow.dem.simulation import BlowUpError, EngineSettings, PlateControl, Sample, Simulation
from grainflow.dem.state import State, make_state, plate_chain
from grainflow.dem.warm import warm_cache

__all__ = ["Material", "material_from_config", "State", "make_state", "plate_chain",
           "PlateControl", "EngineSettings", "Simulation", "Sample", "BlowUpError", "warm_cache"]
