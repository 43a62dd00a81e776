"""Helpers for workflow tests: a private copy of the workflow, snakemake runs, dry-run parsing."""

import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SNAKEMAKE = [sys.executable, "-m", "snakemake"]


def copy_workflow(dest):
    """Copy what a user clones (Snakefile, workflow/, config/, profiles/, docs/: the report
    reads docs/lammps_reference.yaml; reference/ when there) into ``dest``."""
    shutil.copy(ROOT / "Snakefile", dest / "Snakefile")
    for name in ("workflow", "config", "profiles", "docs", "reference"):
        if (ROOT / name).exists():
            shutil.copytree(ROOT / name, dest / name)
    return dest


def snakemake(workdir, *args, timeout=600):
    """Run snakemake in ``workdir``; returns the CompletedProcess (stdout+stderr in .stdout)."""
    return subprocess.run(SNAKEMAKE + list(args), cwd=workdir, stdout=subprocess.PIPE,
                          stderr=subprocess.STDOUT, text=True, timeout=timeout)


def planned_jobs(output):
    """{rule: count} from the 'Job stats' table of a dry-run."""
    jobs, in_table = {}, False
    for line in output.splitlines():
        if line.startswith("job ") and "count" in line:
            in_table, jobs = True, {}
            continue
        if in_table:
            parts = line.split()
            if not parts or set(line.strip()) <= {"-", " "}:
                continue
            if parts[0] == "total":
                in_table = False
                continue
            if len(parts) == 2 and parts[1].isdigit():
                jobs[parts[0]] = int(parts[1])
    return jobs
