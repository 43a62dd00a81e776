"""Parameters of the reductions, validated.

Keys (all optional; defaults in brackets):

- ``bin_height`` [1.0] height h of the horizontal bins (d), 0 < h <= 10.
- ``bulk_margin`` [1.5] bins closer than this to a plate surface (plate grain
  centre line +- plate grain radius) are not bulk (d), 0 <= margin <= 20.
- ``min_blocks`` [8] fewest blocks for a trusted standard error, 2..1000.
- ``block_factor`` [5.0] block length in units of the integrated
  autocorrelation time, 1 <= factor <= 100.
- ``chunk_frames`` [64] frames read at a time (bounds memory), 1..100000.
- ``settle_time`` [0.0] time discarded at the start of every thin ramp step
  before averaging (sqrt(d/g)), >= 0.
- ``jam_rate`` [0.02] a time block of a thin ramp step counts as flowing when
  its |gamma_dot| exceeds this (sqrt(g/d)), > 0.
"""

import json
import math
from dataclasses import asdict, dataclass


@dataclass(frozen=True)
class ReduceParams:
    """Validated reduction parameters (see the module docstring for meaning and ranges)."""

    bin_height: float = 1.0
    bulk_margin: float = 1.5
    min_blocks: int = 8
    block_factor: float = 5.0
    chunk_frames: int = 64
    settle_time: float = 0.0
    jam_rate: float = 0.02

    def to_dict(self):
        """Plain dict, for provenance attributes."""
        return asdict(self)


_RANGES = {
    "bin_height": (float, 0.0, 10.0, False, "0 < bin_height <= 10"),
    "bulk_margin": (float, 0.0, 20.0, True, "0 <= bulk_margin <= 20"),
    "min_blocks": (int, 2, 1000, True, "integer 2..1000"),
    "block_factor": (float, 1.0, 100.0, True, "1 <= block_factor <= 100"),
    "chunk_frames": (int, 1, 100000, True, "integer 1..100000"),
    "settle_time": (float, 0.0, math.inf, True, "settle_time >= 0"),
    "jam_rate": (float, 0.0, math.inf, False, "jam_rate > 0"),
}


def parse_params(params):
    """Build :class:`ReduceParams` from a dict or a JSON string.

    Raises ValueError naming the field, the value and the allowed range for an
    unknown key, a wrong type or a value out of range.
    """
    if isinstance(params, str):
        try:
            params = json.loads(params) if params.strip() else {}
        except json.JSONDecodeError as err:
            raise ValueError(f"params is not valid JSON: {err}") from err
    if params is None:
        params = {}
    if not isinstance(params, dict):
        raise ValueError(f"params = {params!r} must be a JSON object")
    unknown = sorted(set(params) - set(_RANGES))
    if unknown:
        raise ValueError(f"unknown reduce parameter(s) {unknown}: allowed keys {sorted(_RANGES)}")
    values = {}
    for key, value in params.items():
        kind, lo, hi, lo_closed, text = _RANGES[key]
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ValueError(f"{key} = {value!r} out of range: allowed {text}")
        if kind is int and not float(value).is_integer():
            raise ValueError(f"{key} = {value!r} out of range: allowed {text}")
        v = kind(value)
        ok = math.isfinite(v) or hi == math.inf and v == math.inf
        ok = ok and (v >= lo if lo_closed else v > lo) and v <= hi
        if not ok or not math.isfinite(v):
            raise ValueError(f"{key} = {value!r} out of range: allowed {text}")
        values[key] = v
    return ReduceParams(**values)
