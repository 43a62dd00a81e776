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
