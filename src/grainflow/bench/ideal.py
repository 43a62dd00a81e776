"""What the machine gives a static split: the reference of ``grainflow bench --paired``.

The threaded step loop splits the work of a step into equal shares fixed at
each rebuild and meets at a spin barrier after each of its two phases
(``grainflow.dem.kernels.advance_threads``).  On a shared host the speed of a
vCPU changes while a run lasts (other tenants on its core, the host moving it
between core complexes); a static split then runs at the pace of whichever
thread is slower at the moment, where two separate processes each keep their
own (``docs/benchmark.md``, "Seventeenth round").

:class:`IdealSplit` has that structure and nothing else: T threads, each
running equal units of work on memory of its own (nothing shared), meeting at
the engine's barrier (``grainflow.dem.spin``) after every unit, two units a
step per thread, the work of one step the same on any thread count, the data
in each core's first-level cache.  Its T-thread speed-up over one thread is
what this machine gives arithmetic in the first-level cache, split this way,
in the same minute: the reference the engine's own speed-up is set against,
round by round.  It is not the machine's ceiling for the engine: arithmetic
that keeps a core's execution units busy loses most where the host puts two
vCPUs on one physical core or beside a busy tenant, and the engine, which
mostly waits on memory, loses less there (``docs/benchmark.md``, "Eighteenth
round"); the engine also gains where the T shares of its arrays fit caches
its whole did not.  The concurrent bench (``grainflow.bench.concurrent``)
gives the engine's own ceiling.
"""

from __future__ import annotations

import time

import numba
import numpy as np
from numba import prange

from grainflow._numba import set_threads
from grainflow.dem.spin import INTERPRETED, START_PATIENCE, arrive, barrier, new_words

#: doubles a cache line holds, and the doubles of a thread's row: 32 KiB, in
#: the core's first-level cache, so that the reference measures the time the
#: host gives each thread and not the caches, which the engine's own runs measure
LINE = 8
ROW = 4096


# Compiled afresh in each process (cache=False): a cached copy of this function
# would be keyed to this file only and keep an old barrier after an edit of
# grainflow.dem.spin (numba issue 1833; grainflow._numba stamps the engine's
# own files only).

@numba.njit(cache=False, nogil=True)
def _unit(row, offset, work):
    """One unit: ``work`` read-modify-writes of a row's cache lines (float64),
    one line after another from line ``offset``, round the row; the next offset."""
    lines = row.shape[0] // LINE
    k = offset
    for _ in range(work):
        i = k * LINE
        row[i] = row[i] * 0.999 + 1e-3
        k += 1
        if k == lines:
            k = 0
    return k


@numba.njit(parallel=True, cache=False, nogil=True)
def _split(buf, offsets, units, work, threads):
    """``threads`` threads each run units // threads units of ``work``; unit k of
    thread c works on the first ROW doubles of row r = (c + threads k) % R of
    buf (R, ROW + LINE: a line apart) from offsets[r, 0] (a line a row), and
    the threads meet at a barrier after each unit.  Returns False, nothing
    done, when the threads did not run at once (``spin.arrive``)."""
    rows = buf.shape[0]
    words = new_words()
    ran = np.zeros(threads, np.bool_)
    for c in prange(threads):
        if arrive(words, threads, START_PATIENCE):
            ran[c] = True
            gen = 0
            for k in range(units // threads):
                r = (c + threads * k) % rows
                offsets[r, 0] = _unit(buf[r, :ROW], offsets[r, 0], work)
                gen = barrier(words, threads, gen)
    ok = True
    for c in range(threads):
        ok = ok and ran[c]
    return ok


class IdealSplit:
    """The ideal static split of a T-thread engine (T = ``threads``): one row of
    ``ROW`` doubles a thread, units of ``work`` line updates.  :meth:`run` does
    the work of ``steps`` steps, 2 T units a step, on any thread count that
    divides T: every row gets the same units in the same order on any."""

    def __init__(self, threads, work=1):
        self.threads = int(threads)
        if self.threads < 1:
            raise ValueError(f"threads = {threads}: allowed >= 1")
        self.buf = np.ones((self.threads, ROW + LINE))  # a line apart: no line shared
        self.offsets = np.zeros((self.threads, LINE), np.int64)
        self.work = int(work)
        if self.work < 1:
            raise ValueError(f"work = {work}: allowed >= 1")

    def run(self, threads, steps):
        """Run ``steps`` steps' work on ``threads`` threads; seconds taken."""
        threads = int(threads)
        if threads < 1 or self.threads % threads:
            raise ValueError(f"threads = {threads}: allowed a divisor of {self.threads}")
        if int(steps) < 1:
            raise ValueError(f"steps = {steps}: allowed >= 1")
        if INTERPRETED and threads > 1:
            raise RuntimeError("the ideal split times compiled threads: not with NUMBA_DISABLE_JIT")
        set_threads(threads)
        start = time.perf_counter()
        ok = _split(self.buf, self.offsets, 2 * self.threads * int(steps), self.work, threads)
        seconds = time.perf_counter() - start
        if not ok:
            raise RuntimeError(f"the {threads} threads of the ideal split did not run at once "
                               f"(Numba threading layer {numba.threading_layer()!r})")
        return seconds

    def calibrate(self, step_seconds, steps=200):
        """Set ``work`` so that a step takes about ``step_seconds`` on one thread
        (the engine's step on one thread: a unit is then about its phase on T
        threads); returns the work."""
        if not step_seconds > 0:
            raise ValueError(f"step_seconds = {step_seconds}: allowed > 0")
        self.work = 1000  # line updates a unit while timing
        self.run(1, 1)  # compile
        units = 2 * self.threads * steps
        per_update = min(self.run(1, steps) for _ in range(3)) / (units * self.work)
        self.work = max(1, int(round(step_seconds / (2 * self.threads * per_update))))
        return self.work
