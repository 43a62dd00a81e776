"""The SLURM profile parses and schedules every job with its threads, runtime and memory."""

import re

import pytest
import yaml

from workflow_helpers import ROOT, snakemake


def test_slurm_profile_is_valid_yaml():
    profile = yaml.safe_load((ROOT / "workflow" / "profiles" / "slurm" / "config.yaml").read_text())
    assert profile["executor"] == "slurm"
    assert {"runtime", "mem_mb"} <= set(profile["default-resources"])


def test_slurm_dry_run_lists_jobs_with_resources(workflow_copy):
    pytest.importorskip("snakemake_executor_plugin_slurm")
    out = snakemake(workflow_copy, "--workflow-profile", "workflow/profiles/slurm",
                    "--dry-run", "--config", "fidelity=paper")
    assert out.returncode == 0, out.stdout[-3000:]
    blocks = re.findall(r"rule simulate_deep:\n(.*?)\n\[", out.stdout, flags=re.S)
    # one deep job per Table 1 run of the paper preset and per variant of its sensitivity set
    preset = yaml.safe_load((ROOT / "config" / "fidelity" / "paper.yaml").read_text())
    assert len(blocks) == len(preset["deep"]["runs"]) + len(preset["deep"]["sensitivity"])
    for block in blocks:
        resources = re.search(r"resources: (.*)", block).group(1)
        assert f"runtime={preset['runtime']['deep']}" in resources and "mem_mb=4000" in resources


def test_default_profile_resumes_incomplete_jobs():
    profile = yaml.safe_load((ROOT / "profiles" / "default" / "config.yaml").read_text())
    assert profile["rerun-incomplete"] is True
