"""The spin barrier of the threaded step loop (grainflow.dem.spin): compiled in
a parallel loop, and as the Python threads of the interpreted engine."""

import os
import threading

import numba
import numpy as np
import pytest
from numba import prange

from grainflow._numba import set_threads
from grainflow.dem import spin

NO_JIT = os.environ.get("NUMBA_DISABLE_JIT") == "1"


def _rounds(c, threads, words, log, rounds):
    """Thread c's part of a handshake test: each round, write the round number
    into its slot, meet, check every other slot holds the round, meet again.
    Returns (rounds the others' slots were behind, barriers passed)."""
    behind = 0
    gen = 0
    for r in range(1, rounds + 1):
        log[c] = r
        gen = spin.barrier(words, threads, gen)
        for d in range(threads):
            if log[d] != r:
                behind += 1
        gen = spin.barrier(words, threads, gen)
    return behind, gen


_rounds_compiled = numba.njit(_rounds)


@numba.njit(parallel=True)
def _handshake(threads, rounds):
    """Every thread's (behind, barriers passed) after ``rounds`` rounds of
    ``_rounds`` in one parallel loop."""
    words = spin.new_words()
    log = np.zeros(threads * 8, np.int64)[::8]  # a cache line a slot
    out = np.zeros((threads, 2), np.int64)
    ok = np.zeros(threads, np.bool_)
    for c in prange(threads):
        ok[c] = spin.arrive(words, threads, spin.START_PATIENCE)
        out[c, 0], out[c, 1] = _rounds_compiled(c, threads, words, log, rounds)
    return out, ok


@pytest.mark.skipif(NO_JIT, reason="the compiled barrier")
def test_compiled_barrier_orders_every_round_of_two_threads():
    """Between two barriers every thread sees what the others wrote before the
    first, for thousands of rounds; each thread passes every barrier."""
    if numba.config.NUMBA_NUM_THREADS < 2:
        pytest.skip("needs two Numba threads")
    set_threads(2)
    out, ok = _handshake(2, 20000)
    assert ok.all()
    assert out[:, 0].tolist() == [0, 0]
    assert out[:, 1].tolist() == [40000, 40000]


@pytest.mark.skipif(NO_JIT, reason="the compiled start")
def test_a_thread_alone_gives_up_the_start_and_so_does_a_late_one():
    """``arrive`` on a region whose other thread never comes (as under a
    threading layer that runs the iterations one after another) returns False
    after its patience, and a thread arriving after that returns False at
    once: neither goes on to a barrier that would never open."""
    first = numba.njit(lambda words: spin.arrive(words, 2, 1000))
    words = spin.new_words()
    assert not first(words)
    assert words[spin.START] < 0
    assert not first(words)


def test_python_barrier_orders_every_round_of_python_threads():
    """The interpreted engine's version: Python threads through ``python_threads``."""
    threads, rounds = 3, 50
    words = spin.new_words()
    log = np.zeros(threads, np.int64)
    out = [None] * threads
    spin.python_threads(threads, _rounds, out, words, (threads, words, log, rounds))
    assert out == [(0, 2 * rounds)] * threads


def test_python_threads_raise_a_thread_s_error_and_release_the_others():
    """An exception in one Python thread is raised by ``python_threads``; the
    others, waiting at a barrier, stop instead of waiting for ever."""
    words = spin.new_words()

    def body(c):
        if c == 1:
            raise ValueError("thread 1 failed")
        return spin.barrier(words, 2, 0)

    done = threading.Event()
    errors = []

    def run():
        try:
            spin.python_threads(2, body, [None, None], words, ())
        except ValueError as error:
            errors.append(error)
        done.set()
    threading.Thread(target=run, daemon=True).start()
    assert done.wait(30)
    assert [str(e) for e in errors] == ["thread 1 failed"]
