"""Kill and resume: a simulate job killed with SIGKILL resumes from its last
checkpoint when rerun, and its final file equals that of an uninterrupted run."""

import json
import os
import signal
import subprocess
import sys

import numpy as np
import pytest
from scenes_tiny import make_scene

from grainflow.io import TrajectoryError, open_trajectory
from grainflow.scenes.run import simulate
from grainflow.scenes.runner import FAULT_ENV


def run_cli(scene, out, prep, fault=None):
    env = dict(os.environ)
    env.pop(FAULT_ENV, None)
    if fault:
        env[FAULT_ENV] = fault
    kind = scene["kind"].replace("_", "-")
    cmd = [sys.executable, "-m", "grainflow.cli", "simulate", kind, "--scene", json.dumps(scene),
           "--threads", "1", "--out", out] + (["--prep", prep] if prep else [])
    return subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=300)


def assert_same_trajectory(a_path, b_path):
    a, b = open_trajectory(a_path), open_trajectory(b_path)
    assert a.sizes == b.sizes
    assert set(a.variables) == set(b.variables)
    for name in a.variables:
        np.testing.assert_array_equal(a[name].values, b[name].values, err_msg=name)
    assert a.attrs.keys() == b.attrs.keys()
    for key in a.attrs:
        if key not in ("prep", "git_commit", "code_hash"):  # others edit the shared tree meanwhile
            assert np.all(a.attrs[key] == b.attrs[key]), key
    a.close()
    b.close()


@pytest.mark.parametrize("kind, fault", [
    ("thin_ramp", "commit:2"),   # killed right after the second commit point
    pytest.param("relax", "commit:2", marks=pytest.mark.slow),  # ... inside the first kick branch
    ("deep", "flush:2"),         # killed after the frames were committed, before the engine
])
def test_killed_job_resumes_to_the_uninterrupted_result(tmp_path, kind, fault, thin_prep, deep_prep):
    prep = deep_prep if kind == "deep" else thin_prep
    scene = make_scene(kind)
    ref = simulate(scene, str(tmp_path / "ref.nc"), prep=prep)
    out = str(tmp_path / "run.nc")
    killed = run_cli(scene, out, prep, fault=fault)
    assert killed.returncode == -signal.SIGKILL, killed.stderr[-2000:]
    assert not os.path.exists(out) and os.path.exists(out + ".part")
    assert os.path.exists(out + ".ckpt.json")
    with pytest.raises(FileNotFoundError, match="incomplete"):
        open_trajectory(out)
    with pytest.raises(TrajectoryError, match="incomplete"):
        open_trajectory(out + ".part")
    resumed = run_cli(scene, out, prep)
    assert resumed.returncode == 0, resumed.stderr[-2000:]
    assert "resume: from" in resumed.stderr
    assert_same_trajectory(ref, out)
    leftovers = [f for f in os.listdir(tmp_path) if f.startswith("run.nc") and f != "run.nc"]
    assert leftovers == []


@pytest.mark.slow
def test_preparation_resumes_too(tmp_path):
    scene = make_scene("thin_prep", time=1.0, checkpoint_interval=0.3)
    ref = simulate(scene, str(tmp_path / "ref.npz"))
    out = str(tmp_path / "run.npz")
    assert run_cli(scene, out, None, fault="commit:1").returncode == -signal.SIGKILL
    assert not os.path.exists(out)
    resumed = run_cli(scene, out, None)
    assert resumed.returncode == 0 and "resume: from" in resumed.stderr, resumed.stderr[-2000:]
    from grainflow.dem import Simulation

    a, b = Simulation.from_checkpoint(ref).state, Simulation.from_checkpoint(out).state
    for name in ("x", "y", "vx", "vy", "omega"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)


def test_a_changed_scene_starts_afresh(tmp_path, thin_prep):
    scene = make_scene("thin_ramp")
    out = str(tmp_path / "run.nc")
    assert run_cli(scene, out, thin_prep, fault="commit:1").returncode == -signal.SIGKILL
    scene["protocol"]["delta_max"] = 0.3
    done = run_cli(scene, out, thin_prep)
    assert done.returncode == 0 and "another scene; starting afresh" in done.stderr
    ds = open_trajectory(out)
    assert ds["applied_delta"].values.max() == pytest.approx(0.3)
    ds.close()


def test_cli_reports_bad_input(tmp_path, thin_prep):
    scene = make_scene("thin_ramp")
    bad = run_cli({**scene, "kind": "relax"}, str(tmp_path / "x.nc"), thin_prep)
    assert bad.returncode == 1 and "scene kind = 'relax'" not in bad.stdout
    assert "does not match the subcommand" in bad.stderr or "error" in bad.stderr
    missing = run_cli(scene, str(tmp_path / "x.nc"), str(tmp_path / "nope.npz"))
    assert missing.returncode == 1 and "nope.npz does not exist" in missing.stderr
    wrong = run_cli(scene, str(tmp_path / "x.npz"), thin_prep)
    assert wrong.returncode == 1 and "writes a .nc file" in wrong.stderr


@pytest.mark.slow
def test_sigterm_from_outside_then_resume(tmp_path, thin_prep):
    """A real external kill at an arbitrary moment after the first checkpoint."""
    import time

    scene = make_scene("thin_ramp", delta_step=0.01)  # 81 ramp steps: long enough to be caught
    ref = simulate(scene, str(tmp_path / "ref.nc"), prep=thin_prep)
    out = str(tmp_path / "run.nc")
    cmd = [sys.executable, "-m", "grainflow.cli", "simulate", "thin-ramp", "--scene", json.dumps(scene),
           "--threads", "1", "--prep", thin_prep, "--out", out]
    proc = subprocess.Popen(cmd, stderr=subprocess.DEVNULL)
    deadline = time.time() + 120
    while not os.path.exists(out + ".ckpt.json") and time.time() < deadline and proc.poll() is None:
        time.sleep(0.01)
    time.sleep(0.05)
    proc.send_signal(signal.SIGTERM)
    assert proc.wait(timeout=60) == -signal.SIGTERM
    assert not os.path.exists(out)
    resumed = run_cli(scene, out, thin_prep)
    assert resumed.returncode == 0 and "resume: from" in resumed.stderr, resumed.stderr[-2000:]
    assert_same_trajectory(ref, out)


@pytest.mark.slow
def test_a_damaged_partial_file_makes_the_rerun_start_afresh(tmp_path, thin_prep):
    scene = make_scene("thin_ramp")
    ref = simulate(scene, str(tmp_path / "ref.nc"), prep=thin_prep)
    out = str(tmp_path / "run.nc")
    assert run_cli(scene, out, thin_prep, fault="commit:2").returncode == -signal.SIGKILL
    data = open(out + ".part", "rb").read()
    open(out + ".part", "wb").write(data[: len(data) // 3])
    done = run_cli(scene, out, thin_prep)
    assert done.returncode == 0 and "cannot resume" in done.stderr, done.stderr[-2000:]
    assert_same_trajectory(ref, out)


class _Clock:
    """A wall clock the test moves by hand."""

    def __init__(self):
        self.t = 0.0

    def __call__(self):
        return self.t


def test_progress_in_a_log_file_counts_against_the_run_total():
    import io

    from grainflow.scenes.runner import Progress

    stream, clock = io.StringIO(), _Clock()
    where = {"k": 1}
    prog = Progress(total=1_490_000, initial=0, stage=lambda: f"ramp step {where['k']} of 33",
                    interval=30.0, stream=stream, clock=clock)
    clock.t = 10.0
    prog.update(100_000)
    assert stream.getvalue() == ""  # not yet 30 s
    clock.t = 31.0
    where["k"] = 5
    prog.update(600_000)
    line = stream.getvalue().strip()
    assert line.startswith("progress:  40.3 % (600k of 1.49M steps), ramp step 5 of 33")
    assert "steps/s" in line and "min left" in line
    prog.update(1_490_000)
    prog.close()
    assert stream.getvalue().strip().splitlines()[-1].startswith("progress: 100.0 % (1.49M of 1.49M steps)")


def test_thin_ramp_log_has_one_line_per_ramp_step(tmp_path, thin_prep):
    scene = make_scene("thin_ramp")
    out = str(tmp_path / "ramp.nc")
    res = run_cli(scene, out, thin_prep)
    assert res.returncode == 0, res.stderr
    n_steps = open_trajectory(out).attrs["ramp_deltas"].count(",") + 1
    lines = [ln for ln in res.stderr.splitlines() if "ramp step" in ln and "done" in ln]
    assert len(lines) == n_steps
    assert f"ramp step 1/{n_steps} (up)" in lines[0] and f"ramp step {n_steps}/{n_steps} (down)" in lines[-1]
    assert "progress: 100.0 %" in res.stderr
    assert len(res.stderr.splitlines()) < n_steps + 20
