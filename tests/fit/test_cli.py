"""The `grainflow fit ...` subcommands as the workflow calls them, on synthetic reduced files."""

import importlib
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
    replicas = getattr(importlib.import_module(FITS[cmd][1]), "REPLICAS", ())
    for key, c in rec["constants"].items():
        extra = {"replica_stderr", "replicas", "replica_values"} if key in replicas else set()
        assert {"value", "stderr", "bootstrap_stderr", "units", "description"} | extra == set(c), key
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


@pytest.mark.parametrize("cmd", ["viscosity", "gnu", "q-exponents", "temperature"])
def test_pooled_deep_fits_leave_out_runs_that_are_not_steady(cmd, thin_files, deep_files, tmp_path):
    """A fit pooling bed bins over runs takes only the steady ones and names the others;
    with no steady run left its deep constants are absent, not computed from the others."""
    from .synthetic import make_deep

    drifting = tmp_path / "P50V50.nc"
    ds = make_deep("P50V50", seed=3, sigma_yx=25.0, P_e=50.0)
    ds.attrs["steady"] = 0
    ds.to_netcdf(drifting)
    name = FITS[cmd][0]
    both, alone = tmp_path / f"{name}_both.json", tmp_path / f"{name}_alone.json"
    assert main(["fit", cmd, "--thin", *thin_files, "--deep", *deep_files, str(drifting),
                 "--params", PARAMS, "--out", str(both)]) == 0
    assert main(["fit", cmd, "--thin", *thin_files, "--deep", *deep_files,
                 "--params", PARAMS, "--out", str(alone)]) == 0
    rec_both, rec_alone = json.loads(both.read_text()), json.loads(alone.read_text())
    assert rec_both["deep_not_steady"] == ["P50V50"] and rec_alone["deep_not_steady"] == []
    assert rec_both["constants"] == rec_alone["constants"]
    only = tmp_path / f"{name}_only.json"
    assert main(["fit", cmd, "--thin", *thin_files, "--deep", str(drifting),
                 "--params", PARAMS, "--out", str(only)]) == 0
    rec_only = json.loads(only.read_text())
    assert rec_only["deep_not_steady"] == ["P50V50"] and rec_only["absent"] == []
    none = tmp_path / f"{name}_none.json"
    assert main(["fit", cmd, "--thin", *thin_files, "--deep", "--params", PARAMS, "--out", str(none)]) == 0
    deep_keys = set(rec_alone["constants"]) - set(json.loads(none.read_text())["constants"])
    assert deep_keys and not deep_keys & set(rec_only["constants"])
