"""Every command the README shows runs as written: grainflow and snakemake commands parse
with the programs' own argument parsers, and every named target dry-runs."""

import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()
#: words in the README's commands that stand for a value the reader picks
PLACEHOLDERS = {"NAME", "PARAMS", "OUT", "{N}"}


def readme_commands():
    """(program, argv) of every grainflow / snakemake command in the README's code blocks and
    inline code, ``.venv/bin/`` and ``&&`` chains split off."""
    chunks = []
    for block in re.findall(r"```sh\n(.*?)```", README, flags=re.S):
        chunks += [ln for ln in block.splitlines() if ln.strip() and not ln.lstrip().startswith("#")]
    prose = re.sub(r"```.*?```", "", README, flags=re.S)
    chunks += [c.replace("\n", " ") for c in re.findall(r"`([^`]+)`", prose)]
    out = []
    for chunk in chunks:
        for part in chunk.split("&&"):
            words = shlex.split(part.strip())
            if not words:
                continue
            prog = words[0].removeprefix(".venv/bin/")
            if prog in ("grainflow", "snakemake") and len(words) > 1:
                out.append((prog, words[1:]))
    return out


COMMANDS = readme_commands()


def test_the_readme_shows_commands():
    progs = {p for p, _ in COMMANDS}
    assert progs == {"grainflow", "snakemake"} and len(COMMANDS) >= 8


@pytest.mark.parametrize("argv", [a for p, a in COMMANDS if p == "grainflow"], ids=" ".join)
def test_grainflow_command_parses_as_written(argv):
    from grainflow.cli import build_parser

    args = [w for w in argv if w not in PLACEHOLDERS]
    if len(args) < len(argv):
        args = [args[0], "--help"] if args else ["--help"]  # a template: its command must exist
    try:
        build_parser().parse_args(args)
    except SystemExit as stop:  # --help exits 0; a missing or unknown argument exits 2
        assert stop.code == 0, f"grainflow {' '.join(argv)} does not parse"


@pytest.mark.parametrize("argv", [a for p, a in COMMANDS if p == "snakemake"], ids=" ".join)
def test_snakemake_command_parses_as_written(argv):
    from snakemake.cli import get_argument_parser

    get_argument_parser().parse_args([w for w in argv if w not in PLACEHOLDERS])


def test_every_target_of_the_readme_dry_runs(tmp_path):
    """The targets table's names (what ``snakemake --cores 2 NAME`` takes) all exist."""
    table = README.split("## Targets")[1].split("## ")[0]
    targets = re.findall(r"^\| `([a-z_]+)`", table, flags=re.M)
    assert "all" in targets and "amber" in targets
    sys.path.insert(0, str(ROOT / "tests" / "workflow"))
    from workflow_helpers import copy_workflow, snakemake

    work = copy_workflow(tmp_path)
    res = snakemake(work, "-n", "--cores", "1", *targets, "--config", "fidelity=smoke")
    assert res.returncode == 0, res.stdout[-3000:]
