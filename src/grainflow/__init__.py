"""grainflow: a reproduction of Volfson, Tsimring & Aranson, PRE 68, 021301 (2003).

2D soft-disk DEM of sheared granular layers (``grainflow.dem``), the paper's
scenes (``grainflow.scenes``), netCDF trajectories (``grainflow.io``),
coarse graining (``grainflow.reduce``), theory and continuum solver
(``grainflow.theory``), fits (``grainflow.fit``), figures and report.
"""

__version__ = "0.1.0"
