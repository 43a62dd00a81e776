"""Recommendations follow from the tables and the stated budgets."""

import json
import math

import pandas as pd
import pytest

from grainflow.study import recommend
from grainflow.study.common import Table, row


def timestep_frame():
    rows = []
    # verlet: e error 0.9/ratio (1% needs ratio >= 90: 100 of the grid); gear: 0.18/ratio
    for integ, scale, per_step in (("verlet", 0.9, 1e-7), ("gear", 0.18, 2e-7)):
        for ratio in (10, 20, 50, 100, 200):
            dt = 5e-3 / ratio
            for obs in ("collision_e", "collision_t_c"):
                rows.append(row(setting=f"{integ} {ratio}", observable=obs, units="1",
                                value=1 + scale / ratio, reference=1.0, integrator=integ,
                                dt_ratio=ratio, dt=dt, part="collision"))
            rows.append(row(setting=f"{integ} {ratio}", observable="energy_drift", units="1",
                            value=1e-5, reference=0.0, rel_error=1e-5, integrator=integ,
                            dt_ratio=ratio, dt=dt, part="drift"))
            r = row(setting=f"{integ} {ratio}", observable="thin_rho", units="1", value=0.5,
                    stderr=0.01, reference=0.5, integrator=integ, dt_ratio=ratio, dt=dt, part="thin")
            r.update(cpu_s=per_step * 1000, particle_steps=1000)
            rows.append(r)
    return pd.DataFrame(rows)


def test_timestep_recommendation_takes_the_cheapest_supported_dt():
    rec = recommend.recommend_timestep(timestep_frame(), recommend.BUDGETS["quick"])
    assert rec["per_integrator"]["verlet"]["dt_ratio"] == 100
    assert rec["per_integrator"]["gear"]["dt_ratio"] == 20
    # gear: 2e-7 s per step at dt = t_c/20 beats verlet's 1e-7 s at t_c/100
    assert rec["recommended"]["integrator"] == "gear"
    assert rec["recommended"]["dt_ratio"] == 20
    paper = recommend.recommend_timestep(timestep_frame(), recommend.BUDGETS["paper"])
    assert paper["per_integrator"]["gear"]["dt_ratio"] == 100  # 0.18/ratio <= 0.002


def test_refused_rows_never_support():
    frame = timestep_frame()
    bad = (frame["integrator"] == "gear") & (frame["dt_ratio"] == 20) & (frame["part"] == "thin")
    frame.loc[bad, "value"] = math.nan
    frame.loc[bad, "outcome"] = "refused: dt too large"
    rec = recommend.recommend_timestep(frame, recommend.BUDGETS["quick"])
    assert rec["per_integrator"]["gear"]["dt_ratio"] == 50


def test_a_dt_the_engine_warns_about_is_not_recommended():
    frame = timestep_frame()
    warned = (frame["integrator"] == "gear") & (frame["dt_ratio"] == 20) & (frame["part"] == "thin")
    frame.loc[warned, "outcome"] = "warned: dt = 0.00025 is above t_c/20"
    rec = recommend.recommend_timestep(frame, recommend.BUDGETS["quick"])
    assert rec["per_integrator"]["gear"]["dt_ratio"] == 50
    cand = [c for c in rec["candidates"] if c["integrator"] == "gear" and c["dt_ratio"] == 20][0]
    assert not cand["supported"] and "warned" in cand["failing"][0]


def test_a_dt_without_a_layer_probe_is_not_recommended():
    frame = timestep_frame()
    frame = frame[~((frame["dt_ratio"] == 20) & (frame["part"] == "thin"))]
    rec = recommend.recommend_timestep(frame, recommend.BUDGETS["quick"])
    assert rec["per_integrator"]["gear"]["dt_ratio"] == 50
    cand = [c for c in rec["candidates"] if c["integrator"] == "gear" and c["dt_ratio"] == 20][0]
    assert cand["failing"] == ["thin probe (not run at this dt)"]


def test_statistical_criterion_counts_the_standard_error():
    r = {"value": 11.0, "reference": 10.0, "stderr": 0.5, "rel_error": 0.1}
    assert recommend._stat_ok(r, 0.0)  # 1.0 <= 2 sqrt(2) 0.5
    r["stderr"] = 0.1
    assert not recommend._stat_ok(r, 0.05) and recommend._stat_ok(r, 0.1)


def test_files_round_trip(tmp_path):
    t = Table("timestep", {"integrator": "", "dt_ratio": "", "dt": "", "part": ""})
    t.rows = timestep_frame().to_dict("records")
    csv = tmp_path / "timestep.csv"
    t.write(str(csv), {"preset": "smoke"})
    out = tmp_path / "recommendation.json"
    rec = recommend.recommend_files([str(csv)], str(out), json.dumps({"preset": "smoke"}))
    on_disk = json.loads(out.read_text())
    assert on_disk["per_preset"]["quick"]["timestep"]["recommended"]["integrator"] == "gear"
    assert on_disk["per_preset"]["quick"]["window"]["note"] == "not measured"
    assert rec["measured_at"] == "smoke"
    with pytest.raises(ValueError, match="presets"):
        recommend.recommend_files([str(csv)], str(out), json.dumps({"preset": "paper"}))
    with pytest.raises(FileNotFoundError):
        recommend.recommend_files([str(tmp_path / "nope.csv")], str(out))


def test_window_bias_must_be_within_budget_outright():
    # sub-windows of one run share its noise: a bias of one ramp step is not excused by the se
    rows = []
    for W, s2 in ((1.5, 9.0), (6.0, 11.0), (12.0, 11.0)):
        for obs, v, ref in (("sigma_1", 13.0, 13.0), ("sigma_2", s2, 11.0), ("mu_f", 12.0, 12.0),
                            ("q_exponent", 2.0, 2.0)):
            se = 1.0 if obs.startswith("sigma") else 0.1
            rows.append(row(setting=f"W{W}", observable=obs, units="1", value=v, stderr=se,
                            reference=ref, window=W, settle=0.0))
    rec = recommend.recommend_window(pd.DataFrame(rows), recommend.BUDGETS["quick"])
    assert rec["recommended"]["sample_time"] == 6.0
    assert rec["recommended"]["precision_within_budget"] is True  # largest se / |reference| = 1 / 11 < 0.1


def test_preset_is_compared_with_what_the_study_recommends():
    rec = {"per_preset": {"quick": {
        "timestep": {"recommended": {"integrator": "verlet", "dt": 2.0e-4, "dt_ratio": 25}},
        "window": {"recommended": {"settle_time": 1.0, "sample_time": 6.0}},
        "skin": {"recommended": {"skin": 0.2}},
        "size": {"recommended": {"Lx": 24.0}},
        "deep_length": {"recommended": None, "note": "no measured window meets this budget"}}}}
    preset = {"name": "quick", "engine": {"integrator": "verlet", "dt": 1.99e-4, "skin": 0.3},
              "thin": {"geometry": {"Lx": 50}, "ramp": {"settle_time": 0.5, "sample_time": 12.0}},
              "deep": {"run": {"window": 15.0}},
              "basis": {"engine.dt": "timestep knob, quick, t_c/25"}}
    rows = {r["setting"]: r for r in recommend.compare_preset(rec, preset)}
    assert rows["engine.integrator"]["status"] == "follows"
    assert rows["engine.dt"]["status"] == "follows" and rows["engine.dt"]["basis"].startswith("timestep")
    assert rows["thin.ramp.settle_time"]["status"] == "outside"  # shorter than supported
    assert rows["thin.ramp.sample_time"]["status"] == "safer"
    assert rows["engine.skin"]["status"] == "cost only"
    assert rows["thin.geometry.Lx"]["status"] == "safer"
    assert rows["deep.run.window"]["status"] == "not measured"
    preset["engine"].update(dt=4e-4, integrator="gear")
    rows = {r["setting"]: r for r in recommend.compare_preset(rec, preset)}
    assert rows["engine.dt"]["status"] == "outside" and rows["engine.integrator"]["status"] == "outside"
    assert all(r["status"] == "not measured" for r in recommend.compare_preset(rec, {"name": "paper"}))


def test_a_size_shift_must_exceed_the_seed_spread():
    rows = [row(setting=f"Lx {L}", observable=obs, units="m g / d", value=v, stderr=0.5, reference=ref,
                Lx=float(L), n_grains=10 * L)
            for L, s1, s2 in ((24, 17.5, 12.5), (50, 15.5, 11.5), (100, 12.5, 10.5))
            for obs, v, ref in (("sigma_1", s1, 12.5), ("sigma_2", s2, 10.5))]
    frame = pd.DataFrame(rows)
    alone = recommend.recommend_size(frame, recommend.BUDGETS["quick"])
    assert alone["recommended"] == {"Lx": 100.0}  # one realisation per size: 3 units look like a shift
    protocol = pd.DataFrame([row(setting="seed spread", observable=f"{o}_seed_spread", units="m g / d",
                                 value=sd) for o, sd in (("sigma_1", 1.71), ("sigma_2", 0.96))])
    assert recommend.seed_spread(protocol) == {"sigma_1": 1.71, "sigma_2": 0.96}
    noisy = recommend.recommend_size(frame, recommend.BUDGETS["quick"], recommend.seed_spread(protocol))
    assert noisy["recommended"] == {"Lx": 24.0}  # within the realisation spread
    assert recommend.seed_spread(None) == {}
