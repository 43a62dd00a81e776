"""Two versions of the engine timed against each other in one process: ``grainflow bench-ab``.

A change to the engine is measured against the engine before it: two source
trees (folders holding a ``grainflow`` package, e.g. ``src`` of a ``git
archive`` of each commit), each loaded as its own copy of the package in one
process, the same bed set up in each, then rounds of one run of each in
alternating order.  On a CPU that changes its speed between processes, or
minutes apart, the ratio within a round is the measure; fresh processes per
run compare states of the machine as much as engines.

The process is this file run by path (``python ab.py JOB``), so no copy of the
package is imported before the two that are timed, and both are compiled
afresh in it (a minute or two each): Numba's on-disk caches of two copies of
the package cannot be loaded into one process.
"""

from __future__ import annotations

import importlib
import json
import os
import sys
import tempfile
import time


def thread_env(threads, env=None):
    """A copy of ``env`` (default: this process's environment) for an engine
    process on ``threads`` threads (NUMBA_NUM_THREADS and OMP_NUM_THREADS)."""
    out = dict(os.environ if env is None else env)
    out["NUMBA_NUM_THREADS"] = out["OMP_NUM_THREADS"] = str(int(threads))
    return out


def alternate_rounds(runs, rounds, particle_steps):
    """Time ``rounds`` rounds of one call of each of ``runs`` (name -> callable),
    the order rotated by one from round to round; particle_steps: grains x steps
    of one call.  Returns name -> particle-steps/s of each round."""
    names = list(runs)
    rates = {name: [] for name in names}
    for r in range(int(rounds)):
        shift = r % len(names)
        for name in names[shift:] + names[:shift]:
            start = time.perf_counter()
            runs[name]()
            rates[name].append(particle_steps / (time.perf_counter() - start))
    return rates


def quartiles(values):
    """(first quartile, median, third quartile) of ``values``, as floats."""
    import numpy as np

    q25, med, q75 = np.percentile(values, [25, 50, 75])
    return float(q25), float(med), float(q75)


def ratio_rows(result, **extra):
    """Per ratio of a rounds result (a dict with ``n`` and ``ratios``: name ->
    per-round ratios): its median and quartiles over the rounds.  Returns a list
    of dicts with ``n``, ``ratio`` (name), ``median``, ``q25``, ``q75``,
    ``rounds`` and the items of ``extra``."""
    out = []
    for name, vals in result["ratios"].items():
        q25, med, q75 = quartiles(vals)
        out.append({"n": result["n"], "ratio": name, "median": med, "q25": q25, "q75": q75,
                    "rounds": len(vals), **extra})
    return out


def format_ratio_rows(title, rows, label, width):
    """:func:`ratio_rows` rows as plain text for people: ``title``, then a line a
    row with N, ``label(row)`` padded to ``width``, the median and quartiles."""
    lines = [f"{title} (alternating rounds; median and quartiles of the per-round ratios):"]
    for r in rows:
        lines.append(f"{r['n']:>6}  {label(r):<{width}} {r['median']:6.2f}  "
                     f"({r['q25']:.2f}-{r['q75']:.2f}, {r['rounds']} rounds)")
    return "\n".join(lines)


def check_source(src, name):
    """The absolute path of source tree ``src`` (argument ``name``, for the
    error); raises ValueError unless it holds a ``grainflow`` package."""
    path = os.path.abspath(os.fspath(src))
    if not os.path.isfile(os.path.join(path, "grainflow", "__init__.py")):
        raise ValueError(f"{name} = {src}: not a source tree; allowed: a folder holding "
                         "grainflow/__init__.py (the src folder of a checkout or git archive)")
    return path


def run_ab(src_a, src_b, data_file, warmup=500, steps=1000, threads=1, rounds=20, timeout=3600):
    """Time the engine of source tree ``src_b`` against that of ``src_a`` in one
    fresh process (NUMBA_NUM_THREADS = threads): the bed ``data_file`` (LAMMPS
    data, the bench scene) set up in each, ``warmup`` steps, then ``rounds``
    rounds of one ``steps``-step run of each, A first in even rounds and B
    first in odd ones.  Returns a dict with ``rates`` (``a``, ``b``: particle-
    steps/s of each round), ``ratios`` (B over A, per round), ``median``,
    ``q25``, ``q75`` of those, and the job's parameters."""
    from grainflow.bench.harness import json_run

    job = {"a": check_source(src_a, "src_a"), "b": check_source(src_b, "src_b"),
           "data_file": os.path.abspath(os.fspath(data_file)), "warmup": int(warmup),
           "steps": int(steps), "threads": int(threads), "rounds": int(rounds)}
    for key in ("steps", "threads", "rounds"):
        if job[key] < 1:
            raise ValueError(f"{key} = {job[key]}: allowed >= 1")
    if job["warmup"] < 0:
        raise ValueError(f"warmup = {job['warmup']}: allowed >= 0")
    if not os.path.isfile(job["data_file"]):
        raise ValueError(f"data_file = {data_file}: no such file")
    env = thread_env(job["threads"])
    env.pop("PYTHONPATH", None)
    with tempfile.TemporaryDirectory(prefix="bench-ab-") as cache:
        # both trees compiled afresh in the process: kernels of the same name loaded
        # from two on-disk caches into one process collide (Numba's NRT then fails
        # with "'descr' is NULL")
        env["NUMBA_CACHE_DIR"] = cache
        return json_run([sys.executable, os.path.abspath(__file__), json.dumps(job)], env,
                        timeout, "bench-ab run")


def format_ab(result):
    """One line for people: the median ratio B/A, its quartiles, each side's median rate."""
    import numpy as np

    return (f"B/A {result['median']:.3f} (quartiles {result['q25']:.3f}-{result['q75']:.3f}, "
            f"{result['rounds']} rounds of {result['steps']} steps, {result['threads']} "
            f"thread{'' if result['threads'] == 1 else 's'}); median particle-steps/s "
            f"A {np.median(result['rates']['a']):.3e}, B {np.median(result['rates']['b']):.3e}")


def _load(src, data_file, threads, warmup):
    """A Simulation of the bench scene on ``data_file`` from the grainflow package of
    ``src`` (a copy of its own: earlier copies are dropped from sys.modules, not
    from memory), warmed up."""
    for name in [m for m in sys.modules if m == "grainflow" or m.startswith("grainflow.")]:
        del sys.modules[name]
    sys.path.insert(0, src)
    try:
        harness = importlib.import_module("grainflow.bench.harness")
        loaded = os.path.dirname(os.path.dirname(os.path.abspath(harness.__file__)))
        if os.path.dirname(loaded) != src:
            raise RuntimeError(f"grainflow came from {loaded}, not from {src}")
        data = harness.read_lammps_data(data_file)
        sim = harness.make_simulation(data, harness.SCENE, threads=threads, drive=True)
    finally:
        sys.path.remove(src)
    sim.run(max(warmup, 1))
    return sim


def _worker(job):
    """Body of the process: set up both, time the rounds, print one JSON line."""
    import numpy as np

    sims = {"a": _load(job["a"], job["data_file"], job["threads"], job["warmup"]),
            "b": _load(job["b"], job["data_file"], job["threads"], job["warmup"])}
    steps = job["steps"]
    rates = alternate_rounds({side: lambda sim=sim: sim.run(steps) for side, sim in sims.items()},
                             job["rounds"], sims["a"].n * steps)
    ratios = (np.array(rates["b"]) / np.array(rates["a"])).tolist()
    q25, med, q75 = quartiles(ratios)
    print(json.dumps({**job, "rates": rates, "ratios": ratios, "median": med, "q25": q25,
                      "q75": q75}), flush=True)


if __name__ == "__main__":
    sys.path.pop(0)  # this file's folder: its modules are the package's, loaded per tree
    _worker(json.loads(sys.argv[-1]))
