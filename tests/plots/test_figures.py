"""Every figure renders from synthetic files to PNG + PDF, says what is missing, labels every line,
keeps its axes in the physical range and leaves out empty panels."""

import numpy as np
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


def _draw(paths, name, expected, mutate=None):
    """Draw figure ``name`` from the synthetic tree (after ``mutate(inp)``), its empty panels dropped."""
    from grainflow.plots import FIGURES, load_inputs
    from grainflow.plots.style import drop_empty_panels

    kw = _inputs(paths, name)
    inp = load_inputs(kw["reduced"], kw["fits"], kw["continuum"], kw["trajectories"], expected)
    if mutate:
        mutate(inp)
    res = FIGURES[name](inp)
    drop_empty_panels(res.fig)
    return res


def _close(res):
    import matplotlib.pyplot as plt

    plt.close(res.fig)


@pytest.mark.parametrize("name", sorted(FIGURES))
def test_every_line_is_labelled_and_no_panel_is_empty(synth, name, expected):
    from grainflow.plots.style import figure_problems, has_data

    res = _draw(synth, name, expected)
    try:
        assert figure_problems(res.fig) == []
        assert all(has_data(ax) for ax in res.fig.axes if getattr(ax, "_colorbar", None) is None)
    finally:
        _close(res)


@pytest.mark.parametrize("name, axis, panel", [
    ("rho_vs_delta", "y", 0), ("hysteresis", "y", 1), ("relaxation", "y", 0), ("q_thin", "x", 0),
    ("q_deep", "x", 0), ("deep_viscosity", "x", 1), ("continuum_profiles", "x", 0)])
def test_order_parameter_axes_stay_in_zero_one(synth, name, axis, panel, expected):
    res = _draw(synth, name, expected)
    try:
        ax = res.fig.axes[panel]
        lo, hi = ax.get_ylim() if axis == "y" else ax.get_xlim()
        assert -0.05 <= lo and hi <= 1.05, (lo, hi)
    finally:
        _close(res)


def test_an_outlier_does_not_set_the_scale(synth, expected):
    """One MD rho of -0.5 stays off the rho axis (marked at its edge); one G of 1e-15 does not
    stretch the semi-log panel; nu stays in [0, 1] whatever its error bars."""
    def bad_rho(inp):
        cs = inp.continuum["P10V50"]
        cs["rho_md"][5] = -0.5

    res = _draw(synth, "continuum_profiles", expected, bad_rho)
    try:
        rows = {ax.get_ylabel().split(":")[0]: ax for ax in res.fig.axes if ":" in ax.get_ylabel()}
        ax = rows["P10V50"]
        assert ax.get_xlim()[0] >= -0.05
        assert any(line.get_label() == "outside the axis" for line in ax.lines)
        assert any("outside the axes" in n for n in res.notes)
    finally:
        _close(res)

    from grainflow.plots.style import robust_range

    lo, hi = robust_range(list(np.geomspace(1.0, 100.0, 40)) + [1e-15], log=True)
    assert lo > 0.5 and hi < 200.0

    def bad_g(inp):
        ds = inp.deep["P10V5"]
        ds["nu_se"][:] = 0.5  # error bars wider than the physical range

    res = _draw(synth, "gnu_deep", expected, bad_g)
    try:
        ax_l, ax_s = res.fig.axes[:2]
        assert ax_s.get_ylim()[0] >= 1e-3
        assert 0.0 <= ax_l.get_xlim()[0] and ax_l.get_xlim()[1] <= 1.0
    finally:
        _close(res)


def test_a_panel_without_data_is_left_out(synth_partial, expected):
    res = _draw(synth_partial, "viscosity_thin", expected, lambda inp: inp.thin.clear())
    try:
        # nothing at all: one panel remains and says so
        assert len(res.fig.axes) == 1 and "no reduced thin ramp" in res.fig.axes[0].texts[0].get_text()
    finally:
        _close(res)


def test_thin_viscosity_has_no_inset_and_labels_its_collapse(synth, expected):
    res = _draw(synth, "viscosity_thin", expected)
    try:
        assert len(res.fig.axes) == 3  # the scaled stress is its own panel, not an inset over the data
        labels = res.fig.axes[1].get_legend_handles_labels()[1]
        assert any("paper" in lab for lab in labels)
        assert any(c.has_yerr for c in res.fig.axes[1].containers)
    finally:
        _close(res)


@pytest.mark.parametrize("name", ["deep_profiles", "q_deep", "deep_rates", "deep_viscosity", "gnu_deep",
                                  "deep_stress"])
def test_a_run_that_is_not_steady_is_marked(synth, name, expected):
    """A run whose steady-state test failed (attrs steady = "false", as the reduce
    step writes it) is drawn with "(not steady)" in its label and named in the notes;
    the steady runs keep their plain labels."""
    run = "P20F10" if name == "deep_stress" else "P10V5"

    def unsteady(inp):
        inp.deep[run].attrs["steady"] = "false"

    res = _draw(synth, name, expected, unsteady)
    try:
        labels = [t.get_text() for t in res.fig.texts] + [ax.get_title() for ax in res.fig.axes]
        for ax in res.fig.axes:
            labels += ax.get_legend_handles_labels()[1]
        for legend in res.fig.legends:
            labels += [t.get_text() for t in legend.get_texts()]
        text = " ".join(labels)
        assert f"{run} (not steady)" in text
        assert any(n.startswith("Not steady") and run in n for n in res.notes)
        if name != "deep_stress":
            assert "P50V5 (not steady)" not in text and "P50V5" in text
    finally:
        _close(res)
