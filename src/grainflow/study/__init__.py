"""grainflow.study: the speed-accuracy and extremes study (DESIGN.md).

Each knob (:data:`KNOBS`) runs the project's own engine and pipeline at a
preset-dependent scale (:mod:`grainflow.study.scales`), measures cost (CPU
seconds, particle-steps) against the error of the observables that matter,
and writes a tidy CSV, a JSON description of its columns and a Pareto plot.
:mod:`grainflow.study.recommend` turns the tables into recommended settings.
"""

from grainflow.study.driver import KNOBS, run_knob
from grainflow.study.scales import SCALES, scale

__all__ = ["KNOBS", "run_knob", "SCALES", "scale"]
