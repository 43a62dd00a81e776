"""What the machine gives a second core: ``grainflow bench --concurrent``.

Two threads of one run can gain at most what two independent one-thread runs
gain when they run at the same time: they share the caches past L2, the memory
bus and the host's scheduling of the second vCPU.  This times, in alternating
rounds of separate processes set up once, one one-thread run alone, two
one-thread runs at once, and one two-thread run: the second over the first is
the ceiling of the machine for two threads, the third over the first the
two-thread speedup, and the third over the second how much of the ceiling the
engine's threads reach.
"""

from __future__ import annotations

import json
import os
import queue
import subprocess
import sys
import tempfile
import threading
import time

from grainflow.bench.ab import alternate_rounds, format_ratio_rows, ratio_rows, thread_env

#: the cases of a round, and the ratios reported (name -> (numerator, denominator))
CASES = ("alone", "together", "threads_2")
RATIOS = {"together": ("together", "alone"), "threads_2": ("threads_2", "alone"),
          "threads_2_of_together": ("threads_2", "together")}


class _Worker:
    """One engine process (``argv``, started with the environment ``env``) set up
    on the bench bed and warmed up, that runs ``steps`` steps each time it is
    told to (a line on its stdin) and answers with one JSON line; its stderr
    goes to a file, for the error message.  timeout: seconds it is given for
    each answer (the set-up's or a run's) before it is killed."""

    def __init__(self, argv, env, timeout):
        self.timeout = timeout
        self.err = tempfile.TemporaryFile(mode="w+")
        self.proc = subprocess.Popen(argv, stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                     stderr=self.err, text=True, env=env)
        # its stdout read on a thread of its own, so that an answer can be waited for with a timeout
        self.lines = queue.Queue()
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self):
        for line in self.proc.stdout:
            self.lines.put(line)
        self.lines.put("")

    def send(self):
        """Tell it to run once."""
        self.proc.stdin.write("run\n")
        self.proc.stdin.flush()

    def answer(self):
        """Its next JSON line, as a dict; RuntimeError with its output's tail when
        it exits instead, or gives no answer within the timeout (it is killed)."""
        try:
            line = self.lines.get(timeout=self.timeout)
        except queue.Empty:
            self.proc.kill()
            line = f"no answer within timeout = {self.timeout} s: killed\n"
        if not line.startswith("{"):
            try:
                self.proc.wait(timeout=self.timeout)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
            self.err.seek(0)
            tail = "\n".join((line + self.err.read()).strip().splitlines()[-15:])
            raise RuntimeError(f"concurrent bench worker failed (exit {self.proc.returncode}):\n{tail}")
        return json.loads(line)

    def close(self):
        """End the process (its stdin closed: it exits) and drop the stderr file."""
        try:
            self.proc.stdin.close()
            self.proc.wait(timeout=10)
        except (OSError, subprocess.TimeoutExpired):
            self.proc.kill()
            self.proc.wait()
        self.err.close()


def run_concurrent(data_file, scene, warmup=0, steps=100, rounds=10, timeout=3600):
    """Time one-thread runs of the engine alone and two at once, and a two-thread
    run, on the bench bed ``data_file`` (``scene``: a bench scene dict): three
    worker processes (two on one thread, one on two) set up once and warmed up
    ``warmup`` steps, then ``rounds`` rounds of one ``steps``-step run of each
    case in an order that rotates from round to round.

    Cases: ``alone`` (one one-thread worker, the two taking turns), ``together``
    (both one-thread workers told at once; the round ends when both are done,
    as a two-thread run's step ends when both threads are) and ``threads_2``.
    Returns a dict with ``engine = "concurrent"``, ``n``, ``steps``, ``warmup``,
    ``rounds``, ``threads_used`` (of the two-thread worker), ``rates`` (case ->
    particle-steps/s of each round, ``together`` counting both runs' steps),
    ``spread_together`` (per round, the slower run's time over the faster's:
    how unevenly the machine served the two) and ``ratios`` (name -> per-round
    ratios, see :data:`RATIOS`).  timeout: seconds a worker is given to set up,
    for each run, and to exit after a failure, before it is killed."""
    for key, value in (("steps", steps), ("rounds", rounds)):
        if int(value) < 1:
            raise ValueError(f"{key} = {value}: allowed >= 1")
    if int(warmup) < 0:
        raise ValueError(f"warmup = {warmup}: allowed >= 0")
    path = os.path.abspath(os.fspath(data_file))
    if not os.path.isfile(path):
        raise ValueError(f"data_file = {data_file}: no such file")
    job = {"data_file": path, "scene": scene, "warmup": int(warmup), "steps": int(steps)}
    workers = []
    try:
        for threads in (1, 1, 2):
            argv = [sys.executable, "-m", "grainflow.bench.concurrent",
                    json.dumps({**job, "threads": threads})]
            workers.append(_Worker(argv, thread_env(threads), timeout))
        ready = [w.answer() for w in workers]
        n = ready[0]["n"]
        one, other, two = workers
        turn = [0]
        spread = []

        def alone():
            w = (one, other)[turn[0] % 2]
            turn[0] += 1
            w.send()
            w.answer()

        def together():
            one.send()
            other.send()
            a, b = one.answer()["seconds"], other.answer()["seconds"]
            spread.append(max(a, b) / min(a, b))

        def threads_2():
            two.send()
            two.answer()

        rates = alternate_rounds({"alone": alone, "together": together, "threads_2": threads_2},
                                 rounds, n * int(steps))
    finally:
        for w in workers:
            w.close()
    rates["together"] = [2.0 * r for r in rates["together"]]
    ratios = {name: [a / b for a, b in zip(rates[num], rates[den])]
              for name, (num, den) in RATIOS.items()}
    return {"engine": "concurrent", "n": n, "steps": int(steps), "warmup": int(warmup),
            "rounds": int(rounds), "threads_used": ready[2]["threads_used"], "rates": rates,
            "spread_together": spread, "ratios": ratios}


def summarize_concurrent(result):
    """Per ratio of a :func:`run_concurrent` result: median and quartiles over the
    rounds (:func:`grainflow.bench.ab.ratio_rows`, with ``threads_used``: of the
    two-thread worker, 1 on a bed too small for two)."""
    return ratio_rows(result, threads_used=result["threads_used"])


LABELS = {"together": "two 1-thread processes at once / one alone (the ceiling)",
          "threads_2": "grainflow 2 threads / 1 thread",
          "threads_2_of_together": "grainflow 2 threads / two 1-thread processes"}


def format_concurrent(rows):
    """:func:`summarize_concurrent` rows as plain text for people."""
    def label(row):
        text = LABELS[row["ratio"]]
        if row["threads_used"] < 2:
            text = text.replace("2 threads", "2 threads (1 used)")
        return text

    return format_ratio_rows("concurrent processes", rows, label, 58)


def _serve(job):
    """Body of a worker process: set up, warm up, say ready, then run on each line of stdin."""
    from grainflow.bench.harness import make_simulation, read_lammps_data

    data = read_lammps_data(job["data_file"])
    sim = make_simulation(data, job["scene"], threads=job["threads"], drive=True)
    sim.run(max(job["warmup"], 1))
    print(json.dumps({"ready": True, "n": data.n, "threads_used": int(sim.threads_used)}), flush=True)
    for _ in sys.stdin:
        start = time.perf_counter()
        sim.run(job["steps"])
        print(json.dumps({"seconds": time.perf_counter() - start}), flush=True)


if __name__ == "__main__":
    _serve(json.loads(sys.argv[1]))
