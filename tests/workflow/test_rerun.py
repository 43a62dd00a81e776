"""End to end: the smoke preset runs through, and partial reruns touch only what changed.

Marked ``workflow`` (a few minutes); CI runs it with ``pytest -m workflow``.
"""

import pytest
import yaml

from workflow_helpers import copy_workflow, planned_jobs, snakemake

pytestmark = pytest.mark.workflow

SMOKE = ("--config", "fidelity=smoke")


@pytest.fixture(scope="module")
def smoke_run(tmp_path_factory):
    workdir = copy_workflow(tmp_path_factory.mktemp("smoke"))
    out = snakemake(workdir, "--cores", "2", *SMOKE, timeout=3000)
    assert out.returncode == 0, out.stdout[-5000:]
    return workdir


def test_smoke_produces_every_output(smoke_run):
    res = smoke_run / "results" / "smoke"
    for P in (20, 30, 40):
        assert (res / "sim" / "thin" / f"P{P}_ramp.nc").is_file()
        assert (res / "reduced" / "thin" / f"P{P}_ramp.nc").is_file()
    for run in ("P10V5", "P20F10"):
        assert (res / "sim" / "deep" / f"{run}.nc").is_file()
        assert (res / "continuum" / f"{run}.nc").is_file()
    assert (res / "report" / "report.html").stat().st_size > 0
    assert (res / "report" / "claims.csv").is_file()
    assert not list(res.rglob("*.part")), "temporary files left behind"


def test_nothing_changed_schedules_nothing(smoke_run):
    out = snakemake(smoke_run, "--dry-run", *SMOKE)
    assert out.returncode == 0, out.stdout
    assert planned_jobs(out.stdout) == {}, out.stdout


def test_changing_one_table_row_reruns_only_that_run(smoke_run):
    table = smoke_run / "config" / "table1.tsv"
    original = table.read_text()
    try:
        table.write_text(original.replace("P10V5\t5000\t50\t100\t10\t5\t", "P10V5\t5000\t50\t100\t10\t6\t"))
        out = snakemake(smoke_run, "--dry-run", *SMOKE)
    finally:
        table.write_text(original)
    assert out.returncode == 0, out.stdout
    jobs = planned_jobs(out.stdout)
    # the run and smoke's one variant of it (P10V5_gamma inherits its Table 1 row), nothing else
    assert jobs.get("simulate_deep") == 2 and "P10V5.nc" in out.stdout and "P10V5_gamma.nc" in out.stdout
    assert "P20F10.nc" not in out.stdout.split("Job stats")[0].replace("reduced/deep/P20F10.nc", "")
    for rule in ("simulate_deep_prep", "simulate_thin_prep", "simulate_thin_ramp",
                 "simulate_relaxation", "reduce_thin_ramp", "warm_numba_cache"):
        assert rule not in jobs, (rule, jobs)
    assert jobs.get("reduce_deep_profiles") == 2 and jobs.get("solve_continuum") == 2


def test_changing_one_ramp_reruns_only_that_pressure(smoke_run):
    path = smoke_run / "config" / "config.yaml"
    original = path.read_text()
    try:
        config = yaml.safe_load(original)
        config["thin"]["ramp_overrides"] = {"P30": {"settle_time": 0.6}}
        path.write_text(yaml.safe_dump(config))
        out = snakemake(smoke_run, "--dry-run", *SMOKE)
    finally:
        path.write_text(original)
    assert out.returncode == 0, out.stdout
    jobs = planned_jobs(out.stdout)
    # the override is the pressure's: its every seed (smoke: thin.seeds = 2) reruns, no other
    assert jobs.get("simulate_thin_ramp") == 2 and jobs.get("reduce_thin_ramp") == 2
    assert "sim/thin/P30_ramp.nc" in out.stdout and "sim/thin/P30_seed2_ramp.nc" in out.stdout
    assert "sim/thin/P20_seed2_ramp.nc" not in out.stdout.split("Job stats")[0]
    for rule in ("simulate_thin_prep", "simulate_relaxation", "simulate_deep", "simulate_deep_prep",
                 "reduce_deep_profiles", "solve_continuum"):
        assert rule not in jobs, (rule, jobs)


def test_killed_simulation_resumes_through_the_workflow(smoke_run, tmp_path):
    """A simulation job SIGKILLed right after its first checkpoint (the runner's fault hook)
    is resumed by rerunning the workflow, and its trajectory equals the uninterrupted one."""
    import os

    import numpy as np
    import xarray as xr
    from workflow_helpers import copy_workflow

    workdir = copy_workflow(tmp_path)
    target = "results/smoke/sim/thin/P40_ramp.nc"
    prep = "results/smoke/sim/thin/P40_prep.npz"
    assert snakemake(workdir, "--cores", "1", prep, *SMOKE, timeout=900).returncode == 0
    os.environ["GRAINFLOW_FAULT"] = "commit:1"
    try:
        killed = snakemake(workdir, "--cores", "1", target, *SMOKE, timeout=900)
    finally:
        del os.environ["GRAINFLOW_FAULT"]
    assert killed.returncode != 0, "the fault hook should have killed the job"
    assert not (workdir / target).exists(), "a killed job must not leave its final file"
    assert (workdir / (target + ".ckpt.json")).exists(), "the checkpoint survives the kill"

    out = snakemake(workdir, "--cores", "1", "--rerun-incomplete", target, *SMOKE, timeout=900)
    assert out.returncode == 0, out.stdout[-3000:]
    log = (workdir / "results/smoke/logs/sim/thin/P40_ramp.log").read_text()
    assert "resume: from" in log
    with xr.open_dataset(workdir / target) as resumed, xr.open_dataset(smoke_run / target) as whole:
        np.testing.assert_array_equal(resumed["coordinates"].values, whole["coordinates"].values)
        np.testing.assert_array_equal(resumed["time"].values, whole["time"].values)
        np.testing.assert_array_equal(resumed["contact_fn"].values, whole["contact_fn"].values)
