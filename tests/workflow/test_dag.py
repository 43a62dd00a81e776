"""The DAG of every preset resolves from config alone, and bad config fails early."""

import pytest
import yaml

from workflow_helpers import planned_jobs, snakemake


@pytest.mark.parametrize("preset, deep_runs", [("smoke", 2), ("quick", 5), ("paper", 8)])
def test_dry_run_lists_the_designed_jobs(workflow_copy, preset, deep_runs):
    out = snakemake(workflow_copy, "--dry-run", "--config", f"fidelity={preset}")
    assert out.returncode == 0, out.stdout
    jobs = planned_jobs(out.stdout)
    assert jobs["simulate_thin_ramp"] == 3          # one per pressure of config.yaml
    assert jobs["simulate_thin_prep"] == 3
    assert jobs["simulate_relaxation"] == 1
    assert jobs["simulate_deep"] == deep_runs      # one per Table 1 row in the preset
    assert jobs["reduce_deep_profiles"] == deep_runs
    assert jobs["solve_continuum"] == deep_runs
    assert jobs["reduce_thin_ramp"] == 3 and jobs["reduce_relaxation"] == 1
    assert sum(v for k, v in jobs.items() if k.startswith("fit_")) == 7
    assert sum(v for k, v in jobs.items() if k.startswith("plot_")) == 19
    assert jobs["render_report"] == 1


def test_named_target_builds_only_what_it_needs(workflow_copy):
    out = snakemake(workflow_copy, "--dry-run", "hysteresis", "--config", "fidelity=smoke")
    assert out.returncode == 0, out.stdout
    jobs = planned_jobs(out.stdout)
    assert "simulate_deep" not in jobs and "render_report" not in jobs
    assert jobs["simulate_thin_ramp"] >= 1 and jobs["fit_thin_thresholds"] == 1


def test_presets_write_to_their_own_directories(workflow_copy):
    smoke = snakemake(workflow_copy, "--dry-run", "--config", "fidelity=smoke").stdout
    quick = snakemake(workflow_copy, "--dry-run").stdout
    assert "results/smoke/sim/thin/P40_ramp.nc" in smoke and "results/quick/" not in smoke
    assert "results/quick/sim/thin/P40_ramp.nc" in quick


def _edit(path, change):
    data = yaml.safe_load(path.read_text())
    change(data)
    path.write_text(yaml.safe_dump(data))


@pytest.mark.parametrize("change, field", [
    (lambda c: c.update(colour="red"), "colour"),
    (lambda c: c["thin"].update(pressures=[20, -30, 40]), "pressures"),
    (lambda c: c.update(fidelity="fast"), "fidelity"),
    (lambda c: c["material"]["thin"].update(gamma_n=16.7), "gamma_n"),
])
def test_bad_config_fails_before_any_job(workflow_copy, change, field):
    _edit(workflow_copy / "config" / "config.yaml", change)
    out = snakemake(workflow_copy, "--dry-run")
    assert out.returncode != 0
    assert field in out.stdout
    assert not (workflow_copy / "results").exists()


def test_table1_missing_column_is_named(workflow_copy):
    table = workflow_copy / "config" / "table1.tsv"
    lines = [line.split("\t") for line in table.read_text().splitlines()]
    table.write_text("\n".join("\t".join(cells[:4] + cells[5:]) for cells in lines) + "\n")
    out = snakemake(workflow_copy, "--dry-run")
    assert out.returncode != 0 and "P_e" in out.stdout


def test_lint_is_clean(workflow_copy):
    out = snakemake(workflow_copy, "--lint")
    assert out.returncode == 0, out.stdout
