"""Tests of the ideal static split (grainflow.bench.ideal), the reference of the paired bench."""

import os

import numba
import numpy as np
import pytest

from grainflow.bench.ideal import LINE, ROW, IdealSplit

NO_JIT = os.environ.get("NUMBA_DISABLE_JIT") == "1"
two_threads = pytest.mark.skipif(NO_JIT or numba.config.NUMBA_NUM_THREADS < 2,
                                 reason="needs two compiled Numba threads")


def expected_rows(threads, steps, work):
    """Each row's lines after ``steps`` steps of units of ``work`` updates, in NumPy:
    every row gets 2 steps units, each going on from where the last one ended."""
    line = np.ones(ROW // LINE)
    updates = 2 * steps * work
    for k in range(updates):
        i = k % line.size
        line[i] = line[i] * 0.999 + 1e-3
    return np.tile(line, (threads, 1)), updates % line.size


@pytest.mark.parametrize("work", [5, 700])  # within a row; round it
def test_one_thread_does_every_unit_in_order(work):
    split = IdealSplit(2, work=work)
    split.run(1, 3)
    lines, offset = expected_rows(2, 3, work)
    np.testing.assert_array_equal(split.buf[:, :ROW:LINE], lines)
    assert (split.buf[:, :ROW].reshape(2, -1, LINE)[:, :, 1:] == 1.0).all()  # one double a line
    assert (split.buf[:, ROW:] == 1.0).all()  # the line between the rows
    assert (split.offsets[:, 0] == offset).all()


@two_threads
def test_two_threads_do_the_same_work_as_one():
    """Each row gets the same units in the same order on one thread and on two."""
    one, two = IdealSplit(2, work=300), IdealSplit(2, work=300)
    one.run(1, 4)
    two.run(2, 4)
    np.testing.assert_array_equal(one.buf, two.buf)
    np.testing.assert_array_equal(one.offsets, two.offsets)


@pytest.mark.skipif(NO_JIT, reason="calibrates compiled code")
def test_calibrate_sets_a_whole_positive_work():
    split = IdealSplit(2)
    work = split.calibrate(1e-4, steps=5)
    assert isinstance(work, int) and work >= 1 and split.work == work


@pytest.mark.parametrize("make, message", [
    (lambda: IdealSplit(0), "threads = 0: allowed >= 1"),
    (lambda: IdealSplit(2, work=0), "work = 0: allowed >= 1"),
    (lambda: IdealSplit(2).run(3, 1), "threads = 3: allowed a divisor of 2"),
    (lambda: IdealSplit(2).run(1, 0), "steps = 0: allowed >= 1"),
    (lambda: IdealSplit(2).calibrate(0.0), "step_seconds = 0.0: allowed > 0"),
])
def test_bad_parameters_name_the_field_and_the_range(make, message):
    with pytest.raises(ValueError, match=message):
        make()
