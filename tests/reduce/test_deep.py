"""Profiles with known answers: lattice stress and nu = pi/4, a resting pile, rigid
translation, contact classes, plate shear stress and a linear velocity profile."""

import numpy as np
import pytest

from grainflow.reduce import reduce_deep

P0 = {"bulk_margin": 0.0, "min_blocks": 4}


def lattice_file(synth, path, nframes=4, fx=2.0, ft_h=0.3, fy=5.0, ft_v=-0.4, nx=6, ny=6,
                 vx=None, vy=None):
    x, y, horiz, vert = synth.lattice(nx, ny)
    ci = np.concatenate([horiz[:, 0], vert[:, 0]])
    cj = np.concatenate([horiz[:, 1], vert[:, 1]])
    fn = np.concatenate([np.full(len(horiz), fx), np.full(len(vert), fy)])
    ft = np.concatenate([np.full(len(horiz), ft_h), np.full(len(vert), ft_v)])
    solid = np.concatenate([np.ones(len(horiz), bool), np.zeros(len(vert), bool)])
    frames = [synth.frame(x, y, vx, vy, time=0.01 * k, contacts=(ci, cj, fn, ft, solid))
              for k in range(nframes)]
    labels = [{"phase": 1} for _ in range(nframes)]
    return synth.write(path, np.full(len(x), 0.5), np.zeros(len(x)), nx, frames, labels, attrs=synth.deep_attrs)


@pytest.mark.parametrize("h", [1.0, 0.5])
def test_static_square_lattice_stress_and_packing_fraction(synth, tmp_path, h):
    path = lattice_file(synth, tmp_path / "lattice.nc")
    ds = reduce_deep(path, {**P0, "bin_height": h})
    assert np.allclose(ds["nu"], np.pi / 4, rtol=1e-6)
    inner = (ds["y"] > 1.0) & (ds["y"] < 5.0)
    d = ds.sel(y=inner)
    # one horizontal contact (solid) and one vertical contact (fluid) per unit cell
    assert np.allclose(d["sigma_xx"], 2.0, rtol=1e-6)
    assert np.allclose(d["sigma_yy"], 5.0, rtol=1e-6)
    # xy and yx apart: horizontal ft gives sigma_xy = -ft (t = (0, -1)), vertical gives sigma_yx = +ft
    assert np.allclose(d["sigma_xy"], -0.3, rtol=1e-6)
    assert np.allclose(d["sigma_yx"], -0.4, rtol=1e-6)
    assert np.allclose(d["sigma_s_xx"], 2.0, rtol=1e-6) and np.allclose(d["sigma_s_yy"], 0.0)
    assert np.allclose(d["sigma_f_yy"], 5.0, rtol=1e-6) and np.allclose(d["sigma_f_xy"], 0.0)
    assert np.allclose(d["sigma_k_xx"], 0.0) and np.allclose(d["T"], 0.0)
    # known classes: Z = 4, Z_s = 2 inside, rho = 1/2
    assert np.allclose(d["Z"], 4.0) and np.allclose(d["Z_s"], 2.0) and np.allclose(d["rho"], 0.5)
    assert np.allclose(d["sigma_yy_se"], 0.0, atol=1e-9)


def test_rho_is_a_ratio_of_time_averages(synth, tmp_path):
    x, y, horiz, vert = synth.lattice(4, 4)
    pairs = np.concatenate([horiz, vert])
    frames = []
    # frame 0: all 28 contacts solid; frame 1: only the 16 horizontal ones, none solid
    for k, (sel, solid) in enumerate([(slice(None), True), (slice(0, 16), False)]):
        p = pairs[sel]
        frames.append(synth.frame(x, y, time=0.01 * k, contacts=(
            p[:, 0], p[:, 1], np.ones(len(p)), np.zeros(len(p)), np.full(len(p), solid))))
    path = synth.write(tmp_path / "rho.nc", np.full(16, 0.5), np.zeros(16), 4, frames,
                       [{"phase": 1}, {"phase": 1}], attrs=synth.deep_attrs)
    ds = reduce_deep(path, {**P0, "min_blocks": 2})
    inner = ds.sel(y=[1.5, 2.5])
    # per grain inside: frame 0 Z = 4 (all solid), frame 1 Z = 2 (none): rho = 4 / (4 + 2)
    assert np.allclose(inner["rho"], 4 / 6)
    assert np.allclose(inner["Z"], 3.0) and np.allclose(inner["Z_s"], 2.0)
    assert np.allclose(inner["rho_blocks"], [[1.0, 1.0], [0.0, 0.0]])


def test_resting_pile_carries_the_weight_above(synth, tmp_path):
    nx, ny, nf = 3, 8, 200
    rng = np.random.default_rng(11)
    x, y, _, vert = synth.lattice(nx, ny)
    row_j = vert[:, 1] // nx  # j below i: the contact carries the weight of rows above j
    weight = (ny - 1 - row_j).astype(float)  # m = 1, g = 1 per grain
    frames = []
    for k in range(nf):
        fn = weight + rng.normal(0, 0.3, len(weight))
        frames.append(synth.frame(x, y, time=0.01 * k, contacts=(
            vert[:, 0], vert[:, 1], fn, np.zeros(len(fn)), np.ones(len(fn), bool))))
    path = synth.write(tmp_path / "pile.nc", np.full(nx * ny, 0.5), np.zeros(nx * ny), nx, frames,
                       [{"phase": 1}] * nf, attrs=synth.deep_attrs)
    ds = reduce_deep(path, P0)
    d = ds.isel(y=slice(1, None))  # the bottom row stands on a floor that is not in the file
    above = ny - d["y"].values  # rows (grains per column, weight m g each) above the bin centre
    dev = np.abs(d["sigma_yy"].values - above)
    assert np.all(dev < 4 * d["sigma_yy_se"].values)
    assert np.all(d["sigma_yy_se"] > 0) and np.all(d["sigma_yy_se"] < 0.1)
    assert np.allclose(d["sigma_xx"], 0.0) and np.allclose(d["sigma_s_yy"], d["sigma_yy"])


def test_uniform_translation_has_no_kinetic_stress(synth, tmp_path):
    n = 6 * 6
    vx, vy = np.full(n, 1.5), np.full(n, -0.7)
    ds = reduce_deep(lattice_file(synth, tmp_path / "t.nc", vx=vx, vy=vy), P0)
    for c in ("xx", "xy", "yx", "yy"):
        assert np.allclose(ds[f"sigma_k_{c}"], 0.0, atol=1e-9)
    assert np.allclose(ds["T"], 0.0, atol=1e-9) and np.allclose(ds["u"], 1.5)
    # alternate +-a on top of the translation: sigma_k_xx = n m a^2 / A = a^2, T = a^2/2
    a = 0.4
    vx2 = vx + a * (-1.0) ** np.arange(n)
    ds = reduce_deep(lattice_file(synth, tmp_path / "t2.nc", vx=vx2, vy=vy), P0)
    assert np.allclose(ds["u"], 1.5) and np.allclose(ds["sigma_k_xx"], a * a)
    assert np.allclose(ds["sigma_k_yy"], 0.0, atol=1e-9) and np.allclose(ds["T"], a * a / 2)


def sheared_plate_file(synth, path, gd=0.3, sigma=-12.0, nf=120, Lx=10, H=10.0, seed=0):
    rng = np.random.default_rng(seed)
    rows = np.arange(2.5, H - 1.0, 1.0)
    x, y, r, body, _ = synth.plate_layer(Lx, H, rows)
    frames, labels = [], []
    for k in range(nf):
        vx = gd * (y - 2.0) + rng.normal(0, 0.05, len(y))
        vx[body == 1] = 0.0
        vx[body == 2] = gd * (H - 2.0)
        plate = {"plate_y": [1.0, H], "plate_fx": [-sigma * Lx, sigma * Lx + rng.normal(0, 5.0)],
                 "plate_vx": [0.0, gd * (H - 2.0)]}
        frames.append(synth.frame(x, y, vx, None, time=0.05 * k, plate=plate))
        labels.append({"phase": int(k >= 20)})
    attrs = synth.deep_attrs
    return synth.write(path, r, body, Lx, frames, labels, attrs=attrs)


def test_plate_shear_stress_and_linear_profile(synth, tmp_path):
    ds = reduce_deep(sheared_plate_file(synth, tmp_path / "deep.nc"), {"bulk_margin": 1.5})
    assert ds.attrs["sigma_yx_plate"] == pytest.approx(-12.0, abs=4 * ds.attrs["sigma_yx_plate_se"])
    assert 0 < ds.attrs["sigma_yx_plate_se"] < 0.2
    bulk = ds["bulk"].values == 1
    assert bulk.sum() == 3  # bins inside [3.5, 7.5]: surfaces 2 and 9, margin 1.5
    assert np.allclose(ds["gamma_dot"].values[bulk], 0.3, atol=4 * ds["gamma_dot_se"].values[bulk].max())
    assert np.all(np.isnan(ds["gamma_dot"].values[~bulk]))
    assert ds.attrs["run"] == "P10V5" and ds.attrs["P_e"] == 10.0 and ds.attrs["V"] == 5.0
    assert ds.attrs["steady_start"] == pytest.approx(1.0) and ds.attrs["n_frames"] == 100
    assert ds["nu_blocks"].dims == ("block", "y")
    assert ds.attrs["y_bottom_surface"] == pytest.approx(2.0)
    assert np.allclose(ds["height"], ds["y"] - 2.0)


def test_every_bin_of_every_profile_has_its_own_correlation_time_and_flag(synth, tmp_path):
    ds = reduce_deep(sheared_plate_file(synth, tmp_path / "deep.nc"), {"bulk_margin": 1.5})
    bulk = ds["bulk"].values == 1
    for name in ("nu", "u", "rho", "sigma_yx", "gamma_dot"):
        assert ds[f"{name}_tau"].dims == ds[f"{name}_se_reliable"].dims == ("y",)
        assert ds[f"{name}_tau"].attrs["units"] == "sqrt(d/g)"
        tau = ds[f"{name}_tau"].values[bulk]
        assert np.all(tau[np.isfinite(tau)] >= 0.05 * (1 - 1e-9))  # at least one sample interval (0.05)
    for name in ("nu", "u", "rho", "Z", "sigma_yx", "sigma_yy"):
        frac = ds.attrs[f"se_reliable_fraction_{name}"]
        assert frac == pytest.approx(ds[f"{name}_se_reliable"].values[bulk].mean())
    every = all(ds.attrs[f"se_reliable_fraction_{k}"] == 1 for k in ("nu", "u", "rho", "Z", "sigma_yx", "sigma_yy"))
    assert ds.attrs["se_reliable"] == int(every)
    # the block values keep one plan for every bin (rectangular), whatever each bin's own
    assert ds["u_blocks"].shape == (ds.attrs["n_blocks"], ds.sizes["y"])


def test_bins_cover_the_top_plate_of_the_steady_window_only(synth, tmp_path):
    rows = np.arange(2.5, 9.0, 1.0)
    frames, labels = [], []
    for k, H in enumerate([30.0, 30.0, 10.0, 10.0, 10.0]):  # the plate comes down before phase 1
        x, y, r, body, _ = synth.plate_layer(10, H, rows)
        frames.append(synth.frame(x, y, time=0.1 * k, plate={"plate_y": [1.0, H]}))
        labels.append({"phase": int(H == 10.0)})
    path = synth.write(tmp_path / "d.nc", r, body, 10, frames, labels, attrs=synth.deep_attrs)
    ds = reduce_deep(path, {"min_blocks": 2})
    assert ds["y"].values[-1] == pytest.approx(10.5) and ds["y"].values[0] == pytest.approx(0.5)
    assert np.all(ds["nu"] > 0.3)  # every bin holds grains of the window's frames
    assert ds.attrs["y_top_surface"] == pytest.approx(9.0)


def test_plate_and_bed_readings_and_their_difference_are_reported(synth, tmp_path):
    ds = reduce_deep(sheared_plate_file(synth, tmp_path / "deep.nc"), {"bulk_margin": 1.5})
    a = ds.attrs
    assert np.isfinite(a["sigma_yx_bed"]) and a["sigma_yx_bed_se"] >= 0
    assert a["sigma_yx_plate_minus_bed"] == pytest.approx(a["sigma_yx_plate"] - a["sigma_yx_bed"])
    assert a["sigma_yx_plate_minus_bed_se"] == pytest.approx(np.hypot(a["sigma_yx_plate_se"], a["sigma_yx_bed_se"]))
    best = a["sigma_yx_best_source"]
    assert best in ("plate", "bed") and a["sigma_yx_best"] == a[f"sigma_yx_{best}"]
    assert best == "plate"  # no contacts in this file: the bed reading (0 +- 0) is no measurement
    assert a["window_steady"] == 1  # the halves agree, but the bed carries none of the plate's stress:
    assert a["force_balanced"] == 0 and a["steady"] == 0 and a["steady_stress"] == 0
    assert "force balance" in a["unsteady_observables"]


def layered_bed_file(synth, path, plate_over_bed, nf=200, Lx=10, H=10.0, seed=1):
    """Rows of touching grains between plates whose vertical contacts carry a
    tangential force ft(t) (the bed's sigma_yx = ft per unit cell) while the top plate
    reads plate_over_bed * ft(t): a bed in force balance when the ratio is 1."""
    rng = np.random.default_rng(seed)
    rows_y = np.arange(2.5, H - 1.0, 1.0)
    x, y, r, body, rows = synth.plate_layer(Lx, H, rows_y)
    ci = np.concatenate([rows[k + 1] for k in range(len(rows) - 1)])
    cj = np.concatenate([rows[k] for k in range(len(rows) - 1)])
    frames = []
    for k in range(nf):
        ft = -4.0 + rng.normal(0.0, 0.5)
        contacts = (ci, cj, np.full(ci.size, 10.0), np.full(ci.size, ft), np.zeros(ci.size, bool))
        plate = {"plate_y": [1.0, H], "plate_fx": [-plate_over_bed * ft * Lx, plate_over_bed * ft * Lx]}
        frames.append(synth.frame(x, y, time=0.05 * k, contacts=contacts, plate=plate))
    labels = [{"phase": 1} for _ in range(nf)]
    return synth.write(path, r, body, Lx, frames, labels, attrs=synth.deep_attrs)


@pytest.mark.parametrize("ratio, balanced", [(1.0, 1), (1.1, 0)])
def test_a_bed_whose_stress_falls_short_of_the_plate_is_not_steady(synth, tmp_path, ratio, balanced):
    a = reduce_deep(layered_bed_file(synth, tmp_path / "bed.nc", ratio), {"bulk_margin": 1.5}).attrs
    assert a["sigma_yx_bed"] == pytest.approx(-4.0, abs=4 * a["sigma_yx_bed_se"])
    assert 0 < a["sigma_yx_bed_se"] < 0.1  # 200 independent frames of sd 0.5: se 0.035
    assert a["sigma_yx_plate"] == pytest.approx(ratio * a["sigma_yx_bed"], rel=1e-9)
    assert a["force_balanced"] == balanced and a["steady"] == balanced
    assert ("force balance" in a["unsteady_observables"]) == (not balanced)


def test_force_balance_needs_the_scene_tolerance(synth, tmp_path):
    r, body, Lx, frames, labels = _bare_bed(synth)
    path = synth.write(tmp_path / "old.nc", r, body, Lx, frames, labels, scene={}, attrs=synth.deep_attrs)
    with pytest.raises(ValueError, match=r"old\.nc: its scene attribute has no protocol\.steady_tolerance"):
        reduce_deep(path, {"bulk_margin": 1.5})


def _bare_bed(synth, Lx=10, H=10.0):
    x, y, r, body, _ = synth.plate_layer(Lx, H, np.arange(2.5, H - 1.0, 1.0))
    frames = [synth.frame(x, y, time=0.05 * k, plate={"plate_y": [1.0, H]}) for k in range(20)]
    return r, body, Lx, frames, [{"phase": 1}] * 20


def test_force_balance_verdict():
    from grainflow.reduce.deep import force_balanced
    assert force_balanced(2.0, 2.5) and not force_balanced(3.0, 2.5)
    assert not force_balanced(float("nan"), 2.5)


def test_a_deep_file_without_its_run_attributes_is_refused(synth, tmp_path):
    x, y, r, body, _ = synth.plate_layer(10, 10.0, np.arange(2.5, 9.0, 1.0))
    frames = [synth.frame(x, y, None, None, time=0.1 * k, plate={"plate_y": [1.0, 10.0]}) for k in range(8)]
    attrs = {k: v for k, v in synth.deep_attrs.items() if k != "steady"}
    path = synth.write(tmp_path / "old.nc", r, body, 10, frames, [{"phase": 1}] * 8, attrs=attrs)
    with pytest.raises(ValueError, match=r"old\.nc lacks the global attribute 'steady'"):
        reduce_deep(path, {"min_blocks": 2})


def test_plate_error_uses_the_plate_series_own_correlation_time():
    from grainflow.reduce.deep import series_error

    rng = np.random.default_rng(3)
    x = -5.0 + rng.normal(0, 1.0, 4000)
    se, tau, reliable = series_error(x, 5.0, 8)
    assert reliable and tau == pytest.approx(1.0, abs=0.3)
    assert se == pytest.approx(1.0 / np.sqrt(4000), rel=0.3)
    se_short, _, reliable_short = series_error(x[:20], 5.0, 8)
    assert not reliable_short and se_short > se


def test_a_stress_claim_rests_on_the_stress_own_steadiness():
    import json

    from grainflow.reduce.deep import stress_steady, unsteady_observables

    def test(**results):
        return json.dumps({part: {name: {"result": r} for name, r in results.items()}
                           for part in ("transient", "window")})

    creeping = test(sigma_yx_plate="agree", bed_velocity="drift")
    assert unsteady_observables(creeping) == ["bed_velocity"]
    assert stress_steady(creeping, runaway=0) == 1  # the bed creeps, the stress does not
    assert stress_steady(creeping, runaway=1) == 0
    assert stress_steady(test(sigma_yx_plate="drift", bed_velocity="agree"), 0) == 0
    assert stress_steady(test(sigma_yx_plate="agree", plate_vx="drift"), 0) == 0  # a force drive still speeding up
    only_transient = json.dumps({"transient": {"sigma_yx_plate": {"result": "agree"}}, "window": None})
    assert stress_steady(only_transient, 0) == 0 and unsteady_observables(only_transient) == ["(no window test)"]
