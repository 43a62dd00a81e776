"""Every figure renders from synthetic files to PNG + PDF, and says what is missing."""

import pytest

from grainflow.plots import FIGURES, read_png_info, render


def _inputs(paths, name):
    traj = {"geometry_thin": paths["thin_traj"], "geometry_deep": paths["deep_traj"]}.get(name, [])
    return dict(reduced=paths["thin"] + paths["relax"] + paths["deep"], fits=paths["fits"],
                continuum=paths["continuum"], trajectories=traj)


@pytest.mark.parametrize("name", sorted(FIGURES))
def test_figure_renders_png_and_pdf(synth, tmp_path, name, expected):
    out = tmp_path / f"{name}.png"
    render(name, out, expected=expected, metadata={"code_hash": "abc"}, **_inputs(synth, name))
    pdf = out.with_suffix(".pdf")
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert pdf.read_bytes()[:5] == b"%PDF-"
    info = read_png_info(out)
    assert info["figure"] == name and info["code_hash"] == "abc"
    assert not list(tmp_path.glob("*.part"))


def test_figures_read_values_from_the_data(synth, tmp_path, expected):
    res = render("rho_vs_delta", tmp_path / "r.png", expected=expected, **_inputs(synth, "rho_vs_delta"))
    assert res.facts["rho_star"] == pytest.approx(0.61)  # synthetic order_parameter.json
    res = render("relaxation", tmp_path / "x.png", **_inputs(synth, "relaxation"))
    jam, flow = res.facts["branch0"], res.facts["branch1"]
    # synthetic rho(t): 1 - 0.5 exp(-t/0.8) and 0.15 + 0.7 exp(-t/12): t_1/2 = 0.8 ln 2 and ~12 ln 2
    assert jam["t_half"] == pytest.approx(0.8 * 0.693, abs=0.2)
    assert flow["t_half"] == pytest.approx(12 * 0.693, abs=0.6)


@pytest.mark.parametrize("name", ["hysteresis", "q_thin", "continuum_profiles", "relaxation", "deep_stress"])
def test_partial_preset_names_what_is_missing(synth_partial, tmp_path, name, expected):
    res = render(name, tmp_path / f"{name}.png", expected=expected, **_inputs(synth_partial, name))
    text = " ".join(res.notes)
    assert text, f"{name} drew a partial preset without saying what is missing"
    if name == "hysteresis":
        assert "P = 40 was not run" in text and "P = 20" in text
    if name == "q_thin":
        assert "P = 30" in text and "P = 40" in text
    if name == "continuum_profiles":
        assert "P50V50" in text
    if name == "deep_stress":
        assert "P20F10" in text


def test_empty_inputs_draw_empty_panels(tmp_path, expected):
    for name in ("hysteresis", "continuum_profiles", "geometry_thin"):
        out = tmp_path / f"{name}.png"
        render(name, out, expected=expected)
        assert out.exists() and out.with_suffix(".pdf").exists()


def test_unknown_figure_is_rejected(tmp_path):
    with pytest.raises(ValueError, match="not one of"):
        render("fig99", tmp_path / "x.png")


def test_output_must_be_png(synth, tmp_path):
    with pytest.raises(ValueError, match=r"out: .*\.png"):
        render("nu_T_vs_rho", tmp_path / "x.svg", reduced=synth["thin"])
