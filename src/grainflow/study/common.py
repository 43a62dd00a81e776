"""Shared pieces of the study: parameters, cost meter, tidy CSV tables.

Every knob writes a *tidy* CSV: one row per (setting, observable), with the
knob's own setting columns first and then :data:`RESULT_COLUMNS`.  The columns
and their meaning are stated in a JSON file beside the CSV (``KNOB.json``), with
the preset, the scale used and the error budget, so the table reads on its own.
"""

import json
import math
import os
import sys
import time
from contextlib import contextmanager
from dataclasses import dataclass, field


from grainflow.io.atomic import to_jsonable, write_text
from grainflow.scenes.config import ENGINE, required_keys
from grainflow.study.scales import PRESETS

#: result columns shared by every knob, with their meaning
RESULT_COLUMNS = {
    "setting": "short label of the setting (one label per run of the knob)",
    "observable": "name of the measured quantity",
    "units": "units of value, stderr, reference and error (docs/physics.md units)",
    "value": "measured value",
    "stderr": "standard error of value (block averaging or fit), NaN if none",
    "reference": "what value is compared with (analytic, or the most expensive setting)",
    "error": "value - reference (signed)",
    "rel_error": "|error| / |reference| (NaN when reference = 0)",
    "cpu_s": "CPU seconds (time.process_time) of the simulation behind this row",
    "wall_s": "wall-clock seconds (time.perf_counter) of the same",
    "particle_steps": "grains (plate grains included) x time steps simulated for this row",
    "outcome": "ok, or what happened instead (e.g. intermittent, refused: reason)",
}

PARAM_KEYS = {"preset", "engine", "material", "seed"}
#: optional keys: ``thin_base``, the run behind the threshold claims
#: (:func:`grainflow.config.thin_threshold_protocol`), the protocol knob's base
OPTIONAL_KEYS = {"thin_base"}


def parse_params(text):
    """Parse and check the study's ``--params`` JSON.

    ``{"preset": smoke|quick|paper (or tiny, for tests), "engine": {...},
    "material": {"thin": {...}, "deep": {...}}, "seed": int}``, optionally
    ``"thin_base": {...}`` (see :data:`OPTIONAL_KEYS`).
    """
    try:
        params = json.loads(text) if isinstance(text, str) else dict(text)
    except json.JSONDecodeError as err:
        raise ValueError(f"--params is not valid JSON: {err}") from None
    if not isinstance(params, dict):
        raise ValueError(f"--params must be a JSON object, got {type(params).__name__}")
    unknown = sorted(set(params) - PARAM_KEYS - OPTIONAL_KEYS)
    missing = sorted(PARAM_KEYS - set(params))
    if unknown:
        raise ValueError(f"--params has unknown keys {unknown}: allowed "
                         f"{sorted(PARAM_KEYS | OPTIONAL_KEYS)}")
    if missing:
        raise ValueError(f"--params is missing keys {missing}")
    if params["preset"] not in PRESETS:
        raise ValueError(f"--params preset = {params['preset']!r}: allowed {list(PRESETS)}")
    mats = params["material"]
    if not isinstance(mats, dict) or set(mats) != {"thin", "deep"}:
        raise ValueError(f"--params material must have exactly the keys thin and deep, "
                         f"got {sorted(mats) if isinstance(mats, dict) else mats!r}")
    seed = params["seed"]
    if not isinstance(seed, int) or isinstance(seed, bool) or not 0 <= seed < 2**32:
        raise ValueError(f"--params seed = {seed!r} out of range: allowed an integer 0 <= seed < 2^32")
    for which, entry in mats.items():
        if not isinstance(entry, dict) or "polydispersity" not in entry:
            raise ValueError(f"--params material.{which} = {entry!r}: must be a config material "
                             "entry with its polydispersity (config material.thin / .deep)")
    engine = params["engine"]
    if (not isinstance(engine, dict) or not set(required_keys(ENGINE)) <= set(engine)
            or not set(engine) <= set(ENGINE)):
        raise ValueError(f"--params engine = {engine!r}: must give the preset's engine keys "
                         f"{required_keys(ENGINE)}, optionally {sorted(set(ENGINE) - set(required_keys(ENGINE)))} "
                         "(the study adds no defaults of its own)")
    return params


def contact_material(cfg):
    """The contact keys of a config material (drops ``polydispersity``)."""
    return {k: v for k, v in cfg.items() if k != "polydispersity"}


@dataclass
class Cost:
    """CPU and wall seconds and particle-steps of a piece of simulation."""

    cpu_s: float = 0.0
    wall_s: float = 0.0
    particle_steps: float = 0.0

    def __add__(self, other):
        return Cost(self.cpu_s + other.cpu_s, self.wall_s + other.wall_s,
                    self.particle_steps + other.particle_steps)

    def scaled(self, f):
        """This cost times ``f`` (a setting that needs a fraction f of a measured run)."""
        return Cost(self.cpu_s * f, self.wall_s * f, self.particle_steps * f)

    def columns(self):
        return {"cpu_s": self.cpu_s, "wall_s": self.wall_s, "particle_steps": self.particle_steps}


@contextmanager
def measure(cost, particle_steps=0.0):
    """Add the CPU/wall time of the ``with`` body to ``cost`` (a :class:`Cost`).

    CPU time is ``time.process_time`` (all threads of this process).
    """
    c0, w0 = time.process_time(), time.perf_counter()
    try:
        yield cost
    finally:
        cost.cpu_s += time.process_time() - c0
        cost.wall_s += time.perf_counter() - w0
        cost.particle_steps += particle_steps


def row(setting, observable, units, value, reference=math.nan, stderr=math.nan, cost=None,
        outcome="ok", rel_error=None, **params):
    """One result row: setting columns ``params`` + :data:`RESULT_COLUMNS`.

    rel_error defaults to |value - reference| / |reference|; give it for
    quantities that are already relative (e.g. an energy drift, reference 0).
    """
    value = float(value) if value is not None else math.nan
    reference = float(reference) if reference is not None else math.nan
    error = value - reference
    if rel_error is not None:
        rel = float(rel_error)
    elif reference != 0.0 and math.isfinite(reference):
        rel = abs(error) / abs(reference)
    else:
        rel = math.nan
    out = dict(params)
    out.update(setting=setting, observable=observable, units=units, value=value,
               stderr=float(stderr) if stderr is not None else math.nan, reference=reference,
               error=error, rel_error=rel, outcome=outcome)
    out.update((cost or Cost()).columns())
    return out


@dataclass
class Table:
    """The rows of one knob and the description of its columns."""

    knob: str
    param_columns: dict
    rows: list = field(default_factory=list)
    notes: dict = field(default_factory=dict)

    @property
    def columns(self):
        return list(self.param_columns) + list(RESULT_COLUMNS)

    def add(self, **kw):
        self.rows.append(row(**kw))

    def frame(self):
        import pandas as pd

        frame = pd.DataFrame(self.rows, columns=self.columns)
        return frame

    def write(self, csv_path, meta):
        """Write the CSV and ``<csv stem>.json`` (columns, notes, meta), each whole or not at all."""
        frame = self.frame()
        extra = [r for r in self.rows if set(r) - set(self.columns)]
        if extra:
            raise ValueError(f"{self.knob}: rows carry undeclared columns "
                             f"{sorted(set(extra[0]) - set(self.columns))}")
        write_atomic(csv_path, frame.to_csv(index=False, float_format="%.10g"))
        described = {**self.param_columns, **RESULT_COLUMNS}
        side = {"knob": self.knob, "csv": os.path.basename(csv_path),
                "columns": [{"name": c, "description": described[c]} for c in self.columns],
                "notes": self.notes, **meta}
        write_atomic(sidecar_path(csv_path), json.dumps(to_jsonable(side), indent=1) + "\n")
        return frame


def sidecar_path(csv_path):
    """``results/.../KNOB.json`` beside ``KNOB.csv``."""
    root, _ = os.path.splitext(csv_path)
    return root + ".json"


def write_atomic(path, text):
    """Write ``text`` to ``path`` whole or not at all."""
    write_text(path, text)


def log(msg):
    """Progress line on stderr."""
    print(f"[study] {msg}", file=sys.stderr, flush=True)
