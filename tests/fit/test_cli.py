"""The `grainflow fit ...` subcommands as the workflow calls them, on synthetic reduced files."""

import json

import pytest

from grainflow.fit.cli import FITS, register

from .cli_helpers import dispatcher


main = dispatcher(register)


TOP_KEYS = {"name", "inputs", "code_hash", "method", "constants", "data_range", "residuals", "n_points"}
PARAMS = json.dumps({"n_boot": 12, "seed": 1})


@pytest.mark.parametrize("cmd", [c for c in FITS if c != "deep-stress"])
def test_every_fit_writes_its_record(cmd, thin_files, deep_files, tmp_path):
    out = tmp_path / "fits" / f"{FITS[cmd][0]}.json"
    argv = ["fit", cmd, "--thin", *thin_files, "--deep", *deep_files, "--params", PARAMS, "--out", str(out)]
    assert main(argv) == 0
    rec = json.loads(out.read_text())
    assert TOP_KEYS <= set(rec) and rec["name"] == FITS[cmd][0] and rec["absent"] == []
    assert rec["constants"]
    for c in rec["constants"].values():
        assert {"value", "stderr", "bootstrap_stderr", "units", "description"} == set(c)
    assert not list(out.parent.glob("*.part"))


def test_no_deep_files_means_deep_parts_absent(thin_files, tmp_path):
    out = tmp_path / "q.json"
    assert main(["fit", "q-exponents", "--thin", *thin_files, "--deep", "--params", PARAMS,
                 "--out", str(out)]) == 0
    rec = json.loads(out.read_text())
    assert rec["absent"] == ["deep"]
    assert "alpha_thin" in rec["constants"] and "alpha_deep" not in rec["constants"]


def test_deep_stress_with_table(deep_files, tmp_path):
    table = tmp_path / "table1.tsv"
    table.write_text("run\tN\tLx\tLy\tP_e\tV\tF_ratio\tminus_sigma_yx\nP10V5\t5000\t50\t100\t10\t5\t\t5.0\n")
    out = tmp_path / "deep_stress.json"
    assert main(["fit", "deep-stress", "--deep", *deep_files, "--table", str(table), "--params", PARAMS,
                 "--out", str(out)]) == 0
    rec = json.loads(out.read_text())
    assert rec["table1"]["P10V5"]["paper"] == 5.0 and rec["table1"]["P50V5"]["paper"] is None
    assert rec["constants"]["sigma_yx_P10V5"]["bootstrap_stderr"] > 0


def test_errors_are_reported_not_raised(thin_files, tmp_path):
    out = str(tmp_path / "x.json")
    assert main(["fit", "thresholds", "--thin", str(tmp_path / "missing.nc"), "--out", out]) == 1
    assert main(["fit", "thresholds", "--thin", *thin_files, "--params", '{"nboot": 3}', "--out", out]) == 1
    assert main(["fit", "order-parameter", "--thin", "--out", out]) == 1
    assert not (tmp_path / "x.json").exists()


def test_no_bootstrap_when_n_boot_is_zero(thin_files, tmp_path):
    # the speed-accuracy study runs the fits this way
    out = tmp_path / "v.json"
    assert main(["fit", "viscosity", "--thin", *thin_files, "--params", '{"n_boot": 0}', "--out", str(out)]) == 0
    rec = json.loads(out.read_text())
    assert rec["bootstrap"]["n_boot"] == 0 and rec["absent"] == ["deep"]
    assert all(c["bootstrap_stderr"] is None for c in rec["constants"].values())
    assert rec["constants"]["mu_f_P40"]["stderr"] > 0
