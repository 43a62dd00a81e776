"""grainflow.reduce: coarse graining of trajectories into profiles and layer averages.

Horizontal bins with exact circular-segment area fractions (``geometry``),
per-bin moments of each frame (``moments``), fields as ratios of time
averages (``fields``), standard errors by block averaging (``blocking``,
``estimate``), and the three reductions of the study: ``reduce_thin_ramp``,
``reduce_relaxation``, ``reduce_deep`` (files: docs/interfaces.md section 3).
"""

from grainflow.reduce.blocking import SeriesStore, autocorr_time, block_means, block_se, plan_blocks
from grainflow.reduce.deep import reduce_deep
from grainflow.reduce.geometry import Bins, area_below, area_fractions
from grainflow.reduce.output import write_dataset
from grainflow.reduce.params import ReduceParams, parse_params
from grainflow.reduce.relax import reduce_relaxation
from grainflow.reduce.thin import flow_state, reduce_thin_ramp

__all__ = [
    "Bins", "ReduceParams", "SeriesStore", "area_below", "area_fractions", "autocorr_time",
    "block_means", "block_se", "flow_state", "parse_params", "plan_blocks", "reduce_deep",
    "reduce_relaxation", "reduce_thin_ramp", "write_dataset",
]
