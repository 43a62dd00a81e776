"""Provenance of outputs: library versions, git commit, hashes of configs and code.

Every output of the study records these so that a result can be traced to the
code and parameters that made it.  ``CODE_OF`` is the one list of the code each
stage of the workflow runs: its rules pass ``code_hash(CODE_OF[stage])`` as a
parameter (so a code change reruns exactly the stages it touches) and the stage
writes the same hash into its outputs.
"""

import hashlib
import importlib.metadata
import json
import platform
import subprocess
from pathlib import Path

import grainflow
from grainflow.sources import ENGINE, ENGINE_TOOLS, code_hash  # noqa: F401 - the stages' hash

#: libraries whose versions are recorded in outputs
LIBRARIES = ("numpy", "numba", "llvmlite", "scipy", "xarray", "netCDF4", "pandas", "tqdm")


def versions():
    """Versions of grainflow, Python and the numerical libraries, as a dict of str."""
    out = {"grainflow": grainflow.__version__, "python": platform.python_version()}
    for name in LIBRARIES:
        try:
            out[name] = importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            out[name] = None
    return out


def git_commit(path=None):
    """The git commit (40 hex digits, "+dirty" appended when tracked files are
    modified) of the checkout holding ``path`` (default: the grainflow package),
    or None outside a git checkout or without git."""
    where = Path(path) if path is not None else Path(grainflow.__file__).resolve().parent
    if where.is_file():
        where = where.parent
    try:
        head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=where, capture_output=True,
                              text=True, timeout=10)
        if head.returncode != 0:
            return None
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"],
                               cwd=where, capture_output=True, text=True, timeout=10)
    except (OSError, subprocess.SubprocessError):
        return None
    commit = head.stdout.strip()
    return commit + ("+dirty" if dirty.returncode == 0 and dirty.stdout.strip() else "")


def canonical_json(obj):
    """JSON text of ``obj`` with sorted keys and no whitespace (stable across runs)."""
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), allow_nan=False)


def config_hash(obj):
    """sha256 (hex) of the canonical JSON of a JSON-serialisable config ``obj``."""
    return hashlib.sha256(canonical_json(obj).encode("utf-8")).hexdigest()


#: stage of the workflow -> the grainflow subpackages and modules its results depend on.
#: A change in dem/ reruns every simulation; a change in report/ or plots/ reruns no
#: simulation, reduction or fit.
CODE_OF = {
    "warm": ENGINE + ("dem.cli",),  # ``grainflow warm-cache`` lives in dem.cli
    "simulate": ENGINE + ("scenes", "io", "reduce.blocking", "reduce.steady"),  # the steady-state test
    "reduce": ("reduce", "io"),
    "convert": ("io",),
    "fit": ("fit", "theory", "paper", "io", "reduce.params", "reduce.steady"),  # is_not_steady
    "continuum": ("fit", "theory", "paper", "io", "reduce.params", "reduce.steady"),
    "plot": ("plots", "theory", "paper", "io", "fit.ramps", "fit.common", "reduce.params", "reduce.steady"),
    "report": ("report", "plots", "theory", "paper", "io", "fit.ramps", "fit.common", "fit.continuum", "reduce.params",
               "reduce.steady", "study.common", "study.recommend", "study.scales"),
    "study": ENGINE + ("scenes", "reduce", "fit", "theory", "paper", "study", "io", "config", "cli"),
    "recommend": ("study",),
}


def stage_hash(stage):
    """``code_hash`` of the code a workflow stage runs (a key of ``CODE_OF``)."""
    if stage not in CODE_OF:
        raise ValueError(f"stage = {stage!r}: not a stage of CODE_OF; allowed: {', '.join(CODE_OF)}")
    return code_hash(CODE_OF[stage])
