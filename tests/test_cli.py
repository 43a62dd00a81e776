"""The grainflow command: every step registered, help that explains itself."""

import subprocess
import sys

import pytest

from grainflow.cli import build_parser, main

STEPS = ["simulate", "reduce", "fit", "continuum", "plot", "report", "bench", "warm-cache", "study"]


def test_every_step_is_registered():
    help_text = build_parser().format_help()
    for step in STEPS:
        assert step in help_text


@pytest.mark.parametrize("step", STEPS)
def test_each_step_explains_itself(step, capsys):
    with pytest.raises(SystemExit) as exit_info:
        main([step, "--help"])
    assert exit_info.value.code == 0
    assert len(capsys.readouterr().out.splitlines()) > 3


def test_no_step_prints_help_and_fails(capsys):
    assert main([]) == 2
    assert "COMMAND" in capsys.readouterr().out


def test_bad_input_is_a_clean_error():
    out = subprocess.run([sys.executable, "-m", "grainflow", "reduce", "thin", "--params", '{"bin_height": -1}',
                          "--traj", "missing.nc", "--out", "x.nc"], capture_output=True, text=True)
    assert out.returncode == 1
    assert "Traceback" not in out.stderr and "error:" in out.stderr
