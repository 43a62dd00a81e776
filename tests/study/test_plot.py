"""Pareto front and plot of a study table."""

import math

import pandas as pd

from grainflow.study.plot import pareto_front, pareto_plot


def test_pareto_front_keeps_only_non_dominated_points():
    cost = [1.0, 2.0, 3.0, 4.0, 2.5, math.nan]
    error = [0.5, 0.2, 0.3, 0.01, 0.2, 0.0]
    # 3.0/0.3 is dominated by 2.0/0.2; 2.5/0.2 ties in error but costs more; NaN skipped
    assert pareto_front(cost, error) == [0, 1, 3]


def test_plot_writes_a_png_with_zero_and_missing_errors(tmp_path):
    frame = pd.DataFrame({"setting": ["a", "b", "c", "a"], "observable": ["x", "x", "x", "y"],
                          "units": ["1"] * 4, "cpu_s": [1.0, 2.0, 4.0, 1.0],
                          "rel_error": [0.1, 0.01, 0.0, math.nan], "g": ["p", "q", "q", "p"]})
    path = tmp_path / "p.png"
    pareto_plot(frame, str(path), "test", group="g")
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not [p for p in tmp_path.iterdir() if p.name.endswith(".tmp.png")]


def test_plot_leaves_out_panels_without_finite_points(tmp_path, monkeypatch):
    """An observable no setting measured gets no panel; a refused setting is named in its panel."""
    import matplotlib.pyplot as plt

    from grainflow.study import plot as plot_module

    frame = pd.DataFrame({"setting": ["v tc/10", "v tc/20", "v tc/10", "v tc/20"],
                          "observable": ["x", "x", "y", "y"], "units": ["1"] * 4,
                          "cpu_s": [0.0, 2.0, 0.0, math.nan], "rel_error": [math.nan, 0.01, math.nan, math.nan],
                          "outcome": ["refused: dt too large", "ok", "refused: dt too large", "ok"],
                          "integrator": ["v"] * 4})
    seen = {}
    monkeypatch.setattr(plot_module, "save_png", lambda fig, path: seen.update(fig=fig))
    pareto_plot(frame, str(tmp_path / "p.png"), "test", group="integrator")
    fig = seen["fig"]
    visible = [ax for ax in fig.axes if ax.get_visible()]
    assert [ax.get_title() for ax in visible] == ["x"]
    texts = " ".join(t.get_text() for t in visible[0].texts)
    assert "not plotted: v tc/10 (refused)" in texts and "tc/20" in texts  # the label, group prefix dropped
    assert "not drawn: y" in fig._suptitle.get_text()
    plt.close(fig)
