"""The one place that decides Numba's compilation flags.

Every kernel in the package is decorated with :func:`jit` (serial) or
:func:`pjit` (``parallel=True``).  ``cache=True`` keeps compiled code on disk;
``fastmath`` stays off so results are reproducible and IEEE-exact.  The flags
are recorded in every output through :data:`FLAGS`.  Tests may run with
``NUMBA_DISABLE_JIT=1``.
"""

import os

# OpenMP threads waiting at the end of a parallel region spin for a bounded
# while (GOMP_SPINCOUNT, libgomp's documented default) and then sleep.  The
# step loop runs a region per call (its threads meet at spin barriers inside
# it) and a rebuild a few, a millisecond apart: threads that fall asleep at
# once (OMP_WAIT_POLICY=PASSIVE) pay a wake-up per region, which made two
# threads slower than one when a step had regions of its own; unbounded
# spinning (ACTIVE) starves other work on a loaded machine.  The measurements
# behind this are in docs/benchmark.md ("Why two threads were slower than one").
# Read by libgomp when Numba starts its thread pool; an explicit setting wins.
if "OMP_WAIT_POLICY" not in os.environ:
    os.environ.setdefault("GOMP_SPINCOUNT", "300000")

# The threaded step loop meets at spin barriers inside one parallel region, so
# the iterations of a prange must run at once: OpenMP's and the workqueue
# layer's do (one per thread); TBB's may run one after another, which the loop
# detects and reports (grainflow.dem.spin).  TBB is Numba's first choice where
# it is installed; an explicit setting wins.
os.environ.setdefault("NUMBA_THREADING_LAYER_PRIORITY", "omp workqueue tbb")

import functools  # noqa: E402
from pathlib import Path  # noqa: E402

import numba  # noqa: E402
from numba.core import caching  # noqa: E402

from grainflow.sources import ENGINE, code_hash, hashed_files  # noqa: E402

FLAGS = {"cache": True, "fastmath": False, "nogil": True, "error_model": "numpy"}


# Numba keys a cached function to the bytes of its own file only, and the code
# it compiled in from other files (the contact law, the layout's constants,
# the spin barrier) is part of that cache: edit contact.py alone and kernels.py
# would go on running the old law (numba issue 1833).  The engine's functions
# are keyed to the hash of all the engine's sources instead.

@functools.lru_cache(maxsize=1)
def engine_stamp():
    """Freshness stamp of the engine's compiled-code cache: ``code_hash`` of
    the engine's sources (grainflow.sources.ENGINE), once a process."""
    return code_hash(ENGINE)


@functools.lru_cache(maxsize=1)
def _engine_files():
    return frozenset(str(f) for f in hashed_files(ENGINE))


class _EngineStamped:
    """Mixin of a Numba cache locator: a function in one of the engine's files
    is stamped with ``engine_stamp``; any other is left to Numba's locators."""

    def get_source_stamp(self):
        return engine_stamp()

    @classmethod
    def from_function(cls, py_func, py_file):
        if str(Path(py_file).resolve()) not in _engine_files():
            return None
        return super().from_function(py_func, py_file)


#: Numba's locators of functions in source files (in its order: NUMBA_CACHE_DIR,
#: the __pycache__ beside the file, the user's cache, and a file inside a zip
#: archive, which an installed engine's files never are), each stamped for the engine
ENGINE_LOCATORS = [
    type("Engine" + c.__name__.lstrip("_"), (_EngineStamped, c), {"__module__": __name__})
    for c in caching.CacheImpl._locator_classes
    if issubclass(c, caching._SourceFileBackedLocatorMixin)]
caching.CacheImpl._locator_classes[:0] = ENGINE_LOCATORS


def jit(*args, **kwargs):
    """``numba.njit`` with the project flags (serial kernels)."""
    opts = dict(FLAGS)
    opts.update(kwargs)
    return numba.njit(*args, **opts)


def pjit(*args, **kwargs):
    """``numba.njit(parallel=True)`` with the project flags (kernels using ``prange``)."""
    opts = dict(FLAGS)
    opts["parallel"] = True
    opts.update(kwargs)
    return numba.njit(*args, **opts)


def set_threads(n):
    """Set the number of Numba worker threads (1 <= n <= NUMBA_NUM_THREADS)."""
    n = int(n)
    limit = numba.config.NUMBA_NUM_THREADS
    if not 1 <= n <= limit:
        raise ValueError(f"threads = {n} out of range: allowed 1..{limit} (NUMBA_NUM_THREADS)")
    numba.set_num_threads(n)
    return n


def engine_flags():
    """Flags and thread count in force, for provenance attributes."""
    return {**FLAGS, "threads": numba.get_num_threads(),
            "disable_jit": bool(int(os.environ.get("NUMBA_DISABLE_JIT", "0") or 0)),
            "numba": numba.__version__}
