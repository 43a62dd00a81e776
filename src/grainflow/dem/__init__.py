"""grainflow.dem: the 2D soft-disk DEM engine (docs/interfaces.md section 1).

Polydisperse disks periodic in x, optional gravity along -y, rough plates as
translating rigid bodies, Hookean spring-dashpot contacts with Cundall-Strack
friction, velocity Verlet or Gear fifth-order integration, cell lists with a
Verlet skin, checkpoint/resume.
"""

from grainflow.dem.material import Material, material_from_config
from grainflow.dem.simulation import (BlowUpError, EngineSettings, PlateControl, PlateReading, Sample,
                                       Simulation)
from grainflow.dem.state import State, make_state, plate_chain
from grainflow.dem.warm import warm_cache

__all__ = ["Material", "material_from_config", "State", "make_state", "plate_chain",
           "PlateControl", "EngineSettings", "Simulation", "Sample", "PlateReading", "BlowUpError",
           "warm_cache"]
