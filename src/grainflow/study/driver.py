"""Run one knob end to end: scale, work dir, table, CSV + JSON + Pareto plot."""

import importlib
import os
import shutil
import tempfile
import time

from grainflow.study.common import log, parse_params
from grainflow.study.plot import pareto_plot
from grainflow.study.scales import scale

#: knob name -> (module, colour column of its Pareto plot)
KNOBS = {
    "timestep": ("grainflow.study.timestep", "integrator"),
    "skin": ("grainflow.study.skin", None),
    "window": ("grainflow.study.window", "settle"),
    "size": ("grainflow.study.size", None),
    "protocol": ("grainflow.study.protocol", "variant"),
    "deep_length": ("grainflow.study.deep_length", None),
    "contact_model": ("grainflow.study.contact_model", "clamp_fn"),
    "extremes": ("grainflow.study.extremes", None),
}
#: knobs whose runs are independent: their module's ``run`` takes ``workers`` (processes)
PARALLEL_KNOBS = ("protocol",)


def run_knob(knob, params, out, plot=None, keep_workdir=False, workers=1):
    """Measure ``knob`` with ``params`` (dict or JSON text, see common.parse_params).

    out: CSV path (``KNOB.json`` with the column descriptions is written beside
    it); plot: PNG path of the Pareto plot (None: none), or of the knob's own
    figure where its module has ``plot(frame, path, preset)`` (extremes: no
    cost-error trade to plot).  Simulations run in a
    temporary directory beside ``out``, removed afterwards unless
    ``keep_workdir``; workers: processes for a knob of PARALLEL_KNOBS (its runs are
    independent; the results do not depend on it).  The total CPU time counts
    the worker processes.  Returns the table as a pandas DataFrame.
    """
    if knob not in KNOBS:
        raise ValueError(f"knob = {knob!r}: allowed {list(KNOBS)}")
    if isinstance(workers, bool) or int(workers) != workers or workers < 1:
        raise ValueError(f"workers = {workers!r} out of range: an integer >= 1")
    params = parse_params(params)
    module_name, group = KNOBS[knob]
    module = importlib.import_module(module_name)
    sc = scale(params["preset"], knob)
    directory = os.path.dirname(os.path.abspath(out))
    os.makedirs(directory, exist_ok=True)
    workdir = tempfile.mkdtemp(prefix=f".{knob}.work.", dir=directory)
    _warm_once()
    t0, c0 = time.perf_counter(), _cpu_s()
    log(f"{knob}: preset {params['preset']}, scale {sc}")
    options = {"workers": int(workers)} if knob in PARALLEL_KNOBS else {}
    try:
        table = module.run(params, sc, workdir, **options)
    finally:
        if not keep_workdir:
            shutil.rmtree(workdir, ignore_errors=True)
    meta = {"preset": params["preset"], "scale": sc, "params": params,
            "total_cpu_s": _cpu_s() - c0, "total_wall_s": time.perf_counter() - t0,
            "code_hash": _code_hash()}
    frame = table.write(out, meta)
    if plot and hasattr(module, "plot"):
        module.plot(frame, plot, params["preset"])
    elif plot:
        pareto_plot(frame, plot, f"{knob} ({params['preset']}): cost vs error", group=group)
    log(f"{knob}: {len(frame)} rows -> {out} ({meta['total_wall_s']:.1f} s wall)")
    return frame


def _cpu_s():
    """CPU seconds of this process and of its ended child processes (the workers)."""
    import resource

    child = resource.getrusage(resource.RUSAGE_CHILDREN)
    return time.process_time() + child.ru_utime + child.ru_stime


_WARM = []


def _warm_once():
    """Compile/load every engine kernel once per process, before anything is timed."""
    if not _WARM:
        from grainflow.dem import warm_cache

        warm_cache()
        _WARM.append(True)


def _code_hash():
    from grainflow.io.provenance import stage_hash

    return stage_hash("study")
