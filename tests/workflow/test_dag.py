"""The DAG of every preset resolves from config alone, and bad config fails early."""

import pytest
import yaml

from workflow_helpers import planned_jobs, snakemake


@pytest.mark.parametrize("preset, table_runs, variants, seeds",
                         [("smoke", 2, 1, 2), ("quick", 5, 2, 3), ("paper", 8, 5, 3)])
def test_dry_run_lists_the_designed_jobs(workflow_copy, preset, table_runs, variants, seeds):
    deep_runs = table_runs + variants  # the report shows the sensitivity set's variants beside their bases
    out = snakemake(workflow_copy, "--dry-run", "--printshellcmds", "--config", f"fidelity={preset}")
    assert out.returncode == 0, out.stdout
    jobs = planned_jobs(out.stdout)
    ramps = 3 * seeds                                # preset thin.seeds per pressure of config.yaml
    assert jobs["simulate_thin_ramp"] == ramps
    assert jobs["simulate_thin_prep"] == ramps
    assert jobs["simulate_relaxation"] == 1
    assert jobs["simulate_deep"] == deep_runs      # one per Table 1 row in the preset
    assert jobs["reduce_deep_profiles"] == deep_runs
    assert jobs["solve_continuum"] == deep_runs
    assert jobs["reduce_thin_ramp"] == ramps and jobs["reduce_relaxation"] == 1
    # the further seeds feed the fits whose errors are the spread of ramps, and nothing else
    res = f"results/{preset}/reduced/thin"
    readers = [line.removeprefix("Shell command: ").split(" --")[0] for line in out.stdout.splitlines()
               if line.startswith("Shell command: grainflow ") and f"{res}/P40_seed2_ramp.nc" in line]
    assert sorted(readers) == ["grainflow fit order-parameter", "grainflow fit q-exponents",
                               "grainflow reduce thin"]
    assert sum(v for k, v in jobs.items() if k.startswith("fit_")) == 7
    assert sum(v for k, v in jobs.items() if k.startswith("plot_")) == 19
    assert jobs["render_report"] == 1


def test_reference_target_keeps_a_finished_preset_and_the_report_follows_it(workflow_copy):
    import json

    out = snakemake(workflow_copy, "--dry-run", "--printshellcmds", "reference", "--config", "fidelity=smoke")
    assert out.returncode == 0, out.stdout
    jobs = planned_jobs(out.stdout)
    assert jobs["reference"] == 1 and jobs["render_report"] == 1
    assert "--out reference/smoke" in out.stdout and "--claims results/smoke/report/claims.csv" in out.stdout
    assert "reference" not in planned_jobs(snakemake(workflow_copy, "--dry-run", "--config", "fidelity=smoke").stdout)
    # a reference folder's summary is a param of the report: a new reference reruns it
    folder = workflow_copy / "reference" / "paper"
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "summary.json").write_text(json.dumps({"preset": "paper", "counts": {"agree": 1}}))
    (folder / "claims.csv").write_text("id,verdict\n")
    shown = snakemake(workflow_copy, "--dry-run", "--printshellcmds", "report", "--config", "fidelity=smoke")
    assert shown.returncode == 0, shown.stdout
    assert "--references reference" in shown.stdout and '"paper"' in shown.stdout


def test_named_target_builds_only_what_it_needs(workflow_copy):
    out = snakemake(workflow_copy, "--dry-run", "hysteresis", "--config", "fidelity=smoke")
    assert out.returncode == 0, out.stdout
    jobs = planned_jobs(out.stdout)
    assert "simulate_deep" not in jobs and "render_report" not in jobs
    assert jobs["simulate_thin_ramp"] >= 1 and jobs["fit_thin_thresholds"] == 1


def test_sensitivity_target_builds_the_variants_and_their_bases(workflow_copy):
    out = snakemake(workflow_copy, "--dry-run", "--printshellcmds", "sensitivity")
    assert out.returncode == 0, out.stdout
    jobs = planned_jobs(out.stdout)
    runs = ["P10V5", "P10V5_heavy", "P10V5_gamma"]  # quick's two variants and their base
    assert jobs["simulate_deep"] == jobs["reduce_deep_profiles"] == jobs["solve_continuum"] == len(runs)
    for run in runs:
        for path in (f"sim/deep/{run}_prep.npz", f"sim/deep/{run}.nc", f"reduced/deep/{run}.nc",
                     f"continuum/{run}.nc"):
            assert f"results/quick/{path}" in out.stdout
    assert "render_report" not in jobs and "P10V50" not in out.stdout
    assert '"top_plate_mass":240.0' in out.stdout and '"gamma_n":16.7' in out.stdout  # P_e L_x in quick's 24-wide box
    paper = snakemake(workflow_copy, "--dry-run", "--printshellcmds", "sensitivity", "--config", "fidelity=paper")
    assert paper.returncode == 0, paper.stdout
    assert '"F_t":500.0' in paper.stdout and '"dt":9.938e-05' in paper.stdout  # P20F10_ratio, P10V5_dt50


def test_no_sensitivity_set_when_the_config_names_none(workflow_copy):
    _edit(workflow_copy / "config" / "config.yaml", lambda c: c["deep"].update(sensitivity=[]))
    out = snakemake(workflow_copy, "--dry-run", "--config", "fidelity=smoke")
    assert out.returncode == 0, out.stdout
    assert planned_jobs(out.stdout)["simulate_deep"] == 2 and "P10V5_gamma" not in out.stdout


def test_presets_write_to_their_own_directories(workflow_copy):
    smoke = snakemake(workflow_copy, "--dry-run", "--config", "fidelity=smoke").stdout
    quick = snakemake(workflow_copy, "--dry-run").stdout
    assert "results/smoke/sim/thin/P40_ramp.nc" in smoke and "results/quick/" not in smoke
    assert "results/quick/sim/thin/P40_ramp.nc" in quick


def _edit(path, change):
    data = yaml.safe_load(path.read_text())
    change(data)
    path.write_text(yaml.safe_dump(data))


def _refusal(output):
    """The lines of a refused run that are ours (Snakemake's own banner lines dropped)."""
    return [line for line in output.splitlines() if line.strip() and not line.startswith(
        ("Using workflow specific profile", "Config file config/config.yaml is extended"))]


def test_pressures_follow_the_config(workflow_copy):
    _edit(workflow_copy / "config" / "config.yaml", lambda c: c["thin"].update(pressures=[20, 25, 40]))
    out = snakemake(workflow_copy, "--dry-run")
    assert out.returncode == 0, out.stdout
    jobs = planned_jobs(out.stdout)
    assert jobs["simulate_thin_ramp"] == jobs["reduce_thin_ramp"] == 9  # quick: thin.seeds = 3
    for P in ("20", "25", "40"):
        for ramp in (f"P{P}", f"P{P}_seed2", f"P{P}_seed3"):
            assert f"results/quick/sim/thin/{ramp}_ramp.nc" in out.stdout
            assert f"results/quick/reduced/thin/{ramp}_ramp.nc" in out.stdout
    assert "P30_" not in out.stdout


def _set_table_cell(run, column, value):
    def change(path):
        lines = [line.split("\t") for line in path.read_text().splitlines()]
        header = next(cells for cells in lines if not cells[0].startswith("#"))  # comments first
        col = header.index(column)
        for cells in lines:
            if cells[0] == run:
                cells[col] = str(value)
        path.write_text("\n".join("\t".join(cells) for cells in lines) + "\n")
    return change


def _yaml_edit(change):
    def edit(path):
        _edit(path, change)
    return edit


@pytest.mark.parametrize("path, change, message", [
    ("config/config.yaml", _yaml_edit(lambda c: c.update(colour="red")),
     "config/config.yaml: unknown key colour: allowed deep, fidelity, material, seed, theory, thin"),
    ("config/config.yaml", _yaml_edit(lambda c: c["thin"].update(pressures=[20, -30, 40])),
     "thin.pressures.1: pressure P = -30.0 out of range: allowed a finite number > 0"),
    ("config/config.yaml", _yaml_edit(lambda c: c.update(fidelity="fast")),
     "config/config.yaml: fidelity = 'fast': allowed one of smoke, quick, paper"),
    ("config/config.yaml", _yaml_edit(lambda c: c.update(seed=-1)), "config/config.yaml: seed = -1: allowed >= 0"),
    ("config/config.yaml", _yaml_edit(lambda c: c["material"]["thin"].update(gamma_n=16.7)),
     "config material.thin (thin thin_prep job at P = 20): scene material: give exactly one of e "
     "(restitution) and gamma_n (got e = 0.92, gamma_n = 16.7)"),
    ("config/config.yaml", _yaml_edit(lambda c: c["thin"].update(relax_pressure=35)),
     "thin.relax_pressure = 35: must be one of thin.pressures = [20, 30, 40]"),
    ("config/config.yaml", _yaml_edit(lambda c: c["material"]["deep"].update(kt_over_kn=0)),
     "config material.deep.kt_over_kn (deep deep_prep job of run P10V5): scene material.kt_over_kn = 0 "
     "with mu = 0.3: k_t = 0 leaves no tangential force"),
    ("config/fidelity/quick.yaml", _yaml_edit(lambda p: p["engine"].update(skin=3.0)),
     "preset quick engine.skin (thin thin_prep job at P = 20): scene engine.skin = 3.0 out of range: "
     "allowed a number with 0.0 < value <= 2.0"),
    ("config/table1.tsv", _set_table_cell("P10V5", "Lx", 51),
     "config/table1.tsv run P10V5: Lx = 51: allowed an even number"),
    ("config/table1.tsv", _set_table_cell("P10V50", "N", -5), "config/table1.tsv run P10V50: N = -5: allowed >= 10"),
    ("config/deep_variants.tsv", _set_table_cell("P10V5_heavy", "overrides", '{"geometry": {"mass": 5}}'),
     "config/deep_variants.tsv run P10V5_heavy: overrides.geometry.mass: unknown key"),
    ("config/deep_variants.tsv", _set_table_cell("P10V5_heavy", "base", "P10V6"),
     "config/deep_variants.tsv run P10V5_heavy: base = 'P10V6' is not a Table 1 run"),
    ("config/fidelity/quick.yaml", _yaml_edit(lambda p: p["deep"].update(sensitivity=["P10V5"])),
     "preset quick deep.sensitivity.0 = 'P10V5': not a variant of "
     "deep.variants = 'config/deep_variants.tsv'"),
])
def test_bad_input_is_refused_in_one_line_before_any_job(workflow_copy, path, change, message):
    change(workflow_copy / path)
    out = snakemake(workflow_copy, "--dry-run")
    assert out.returncode != 0
    lines = _refusal(out.stdout)
    assert len(lines) == 1, out.stdout
    assert lines[0].startswith("grainflow: config refused: ") and message in lines[0], lines[0]
    assert not (workflow_copy / "results").exists()


def test_table1_missing_column_is_named(workflow_copy):
    table = workflow_copy / "config" / "table1.tsv"
    lines = [line.split("\t") for line in table.read_text().splitlines()]
    table.write_text("\n".join("\t".join(cells[:4] + cells[5:]) for cells in lines) + "\n")
    out = snakemake(workflow_copy, "--dry-run")
    assert out.returncode != 0
    assert _refusal(out.stdout) == ["grainflow: config refused: config/table1.tsv run P10V5: P_e is missing"]


def test_lint_is_clean(workflow_copy):
    out = snakemake(workflow_copy, "--lint")
    assert out.returncode == 0, out.stdout
