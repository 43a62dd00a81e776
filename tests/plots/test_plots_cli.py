"""``grainflow plot`` through the dispatcher."""

from grainflow.cli import main
from grainflow.plots import read_png_info


def test_plot_command_writes_png_and_pdf(synth, tmp_path, capsys):
    out = tmp_path / "fig" / "temperature.png"
    rc = main(["plot", "temperature", "--reduced", *map(str, synth["thin"]), "--fits", *map(str, synth["fits"]),
               "--params", '{"pressures": ["20", "30", "40", "50"], "preset": "synthetic"}', "--code", "h1",
               "--out", str(out)])
    assert rc == 0
    assert out.exists() and out.with_suffix(".pdf").exists()
    info = read_png_info(out)
    assert info["preset"] == "synthetic" and info["code_hash"] == "h1"
    assert "P = 50" in capsys.readouterr().err  # asked for but not there: said on stderr


def test_plot_command_rejects_bad_params(tmp_path, capsys):
    rc = main(["plot", "temperature", "--params", "[1, 2", "--out", str(tmp_path / "t.png")])
    assert rc == 1
    assert "--params is not valid JSON" in capsys.readouterr().err
