"""A spin barrier for the threads of one parallel region.

``kernels.advance_threads`` runs all the steps of a call inside one parallel
region, one ``prange`` iteration per thread, and the threads meet at
:func:`barrier` between the phases of a step: a wait of about 0.1
microseconds where ending one parallel region and starting the next costs
several (docs/benchmark.md, fifteenth round).  A spin barrier needs every
iteration to run at once on its own thread; :func:`arrive` checks that at the
start of a region and gives up after ``patience`` spins instead of waiting
for an iteration that a threading layer runs after this one.

The shared words live in an int64 array from :func:`new_words`: the start
count (negative once a thread gave up), the barrier's arrival count and its
generation, each on a cache line of its own.  Compiled code reaches them with
LLVM's atomic operations (``numba.extending.intrinsic``); without the JIT
(``NUMBA_DISABLE_JIT``, where ``kernels`` runs each iteration on a Python
thread) the same protocol runs under a lock.
"""

import platform
import threading
import time

import numba
import numpy as np
from llvmlite import ir
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic, overload

from grainflow._numba import jit

#: the engine runs as Python (NUMBA_DISABLE_JIT): a ``prange`` is a serial loop
INTERPRETED = bool(numba.config.DISABLE_JIT)

#: slots of the shared words (int64), 64 bytes apart
START, COUNT, GENERATION = 0, 8, 16
WORDS = 24
#: start count of a region a thread gave up on
GAVE_UP = -(1 << 40)
#: spins :func:`arrive` waits for the other threads (seconds on this machine)
START_PATIENCE = 1 << 28

_LOCK = threading.Lock()
_SPIN_HINT = {"x86_64": "llvm.x86.sse2.pause", "AMD64": "llvm.x86.sse2.pause"}.get(
    platform.machine())


@jit
def new_words():
    """Fresh shared words for one parallel region (int64, zeros)."""
    return np.zeros(WORDS, np.int64)


# ------------------------------------------------------------ Python versions
# (NUMBA_DISABLE_JIT: the threads are Python threads, the lock orders them)

def arrive(words, threads, patience):
    """Register this thread at the start of a region and wait, at most
    ``patience`` spins, until all ``threads`` have: True when they all did;
    False (for every thread, now and later) when one gave up waiting."""
    with _LOCK:
        old = words[START]
        words[START] += 1
    if old < 0:
        return False
    spins = 0
    while True:
        with _LOCK:
            value = words[START]
            if value >= threads:
                return True
            if spins > patience:
                words[START] = GAVE_UP
                return False
        spins += 1
        time.sleep(0)


def barrier(words, threads, generation):
    """Wait until all ``threads`` have reached this barrier; ``generation``:
    the barriers this thread passed in the region (0 at its start).  Returns
    generation + 1."""
    with _LOCK:
        words[COUNT] += 1
        if words[COUNT] == threads:
            words[COUNT] = 0
            words[GENERATION] += 1
    while True:
        with _LOCK:
            if words[GENERATION] != generation:
                return generation + 1
            if words[START] == GAVE_UP:
                raise RuntimeError("another thread of the region failed")
        time.sleep(0)


# ------------------------------------------------------------ compiled versions

def _word(context, builder, signature, args):
    """Pointer to element args[1] of the int64 array args[0]."""
    ty = signature.args[0]
    array = context.make_array(ty)(context, builder, args[0])
    return cgutils.get_item_pointer(context, builder, ty, array, [args[1]])


@intrinsic
def _fetch_add(typingctx, words, slot, value):
    """words[slot] += value atomically (sequentially consistent); the old value."""
    sig = types.int64(words, types.int64, types.int64)

    def codegen(context, builder, signature, args):
        return builder.atomic_rmw("add", _word(context, builder, signature, args), args[2],
                                  "seq_cst")
    return sig, codegen


@intrinsic
def _load(typingctx, words, slot):
    """words[slot], an acquiring atomic load."""
    sig = types.int64(words, types.int64)

    def codegen(context, builder, signature, args):
        return builder.load_atomic(_word(context, builder, signature, args), "acquire", 8)
    return sig, codegen


@intrinsic
def _store(typingctx, words, slot, value):
    """words[slot] = value, a releasing atomic store."""
    sig = types.void(words, types.int64, types.int64)

    def codegen(context, builder, signature, args):
        builder.store_atomic(args[2], _word(context, builder, signature, args), "release", 8)
        return context.get_dummy_value()
    return sig, codegen


@intrinsic
def _swap_if(typingctx, words, slot, expected, value):
    """words[slot] = value if it still holds expected (compare and swap);
    whether it did."""
    sig = types.boolean(words, types.int64, types.int64, types.int64)

    def codegen(context, builder, signature, args):
        pair = builder.cmpxchg(_word(context, builder, signature, args), args[2], args[3],
                               "seq_cst", "seq_cst")
        return builder.extract_value(pair, 1)
    return sig, codegen


@intrinsic
def _spin_hint(typingctx):
    """The processor's spin-wait hint (x86 pause), nothing elsewhere."""
    sig = types.void()

    def codegen(context, builder, signature, args):
        if _SPIN_HINT is not None:
            fn = cgutils.get_or_insert_function(
                builder.module, ir.FunctionType(ir.VoidType(), []), _SPIN_HINT)
            builder.call(fn, [])
        return context.get_dummy_value()
    return sig, codegen


@overload(arrive, jit_options={"cache": True})
def _arrive_compiled(words, threads, patience):
    def impl(words, threads, patience):
        if _fetch_add(words, START, 1) < 0:
            return False
        spins = 0
        while True:
            value = _load(words, START)
            if value >= threads:
                return True
            if spins > patience:
                # the value can have changed since the load: give up only if not
                if _swap_if(words, START, value, GAVE_UP):
                    return False
                continue
            spins += 1
            _spin_hint()
    return impl


@overload(barrier, jit_options={"cache": True})
def _barrier_compiled(words, threads, generation):
    def impl(words, threads, generation):
        if _fetch_add(words, COUNT, 1) == threads - 1:
            _store(words, COUNT, 0)  # before the generation moves: no thread can arrive again
            _fetch_add(words, GENERATION, 1)
        else:
            while _load(words, GENERATION) == generation:
                _spin_hint()
        return generation + 1
    return impl


def python_threads(threads, body, out, words, args):
    """Run body(c, *args) for c = 0..threads-1 on Python threads at once and
    put each result tuple in out[c] (the interpreted engine's ``prange``);
    words: the region's shared words, which body's barriers use.  The first
    exception of a thread is raised here once all have ended (the others stop
    at their next barrier)."""
    errors = []

    def run(c):
        try:
            out[c] = body(c, *args)
        except BaseException as error:  # noqa: B036 - re-raised below
            errors.append(error)
            with _LOCK:
                words[START] = GAVE_UP
    workers = [threading.Thread(target=run, args=(c,)) for c in range(threads)]
    for w in workers:
        w.start()
    for w in workers:
        w.join()
    if errors:
        raise errors[0]
