# Helpers shared by the stage files: the preset, Table 1, file lists and the
# resolved parameters each rule gets as params (so Snakemake's params trigger
# reruns exactly what a change touches). The resolution itself lives in
# grainflow.config; nothing here reads a produced file, so --dry-run resolves.
import os
import sys
from pathlib import Path

import pandas as pd

from grainflow import config as gfconfig
from grainflow.io.provenance import code_hash as _code_hash

# Jobs call the `grainflow` command of the Python running Snakemake, even when
# its virtual environment is not activated (a conda env, when used, comes first).
envvars:
    "PATH",


_search_path = os.environ["PATH"]
os.environ.update(PATH=os.pathsep.join([os.path.dirname(sys.executable), _search_path]))

PRESET = gfconfig.load_preset(config["fidelity"])
validate(PRESET, "../schemas/fidelity.schema.yaml")

TABLE1 = config["deep"]["table"]
_table_frame = pd.read_csv(TABLE1, sep="\t", dtype={"run": str})
validate(_table_frame, "../schemas/table1.schema.yaml")
TABLE_ROWS = {row["run"]: row for row in gfconfig.read_table1(TABLE1)}
gfconfig.check_study(config, PRESET, list(TABLE_ROWS.values()))

FID = PRESET["name"]
RES = f"results/{FID}"
ENV = "../envs/grainflow.yaml"
THREADS = PRESET["threads"]
RUNTIME = PRESET["runtime"]

PRESSURES = [gfconfig.fmt_pressure(p) for p in config["thin"]["pressures"]]
RELAX_P = gfconfig.fmt_pressure(config["thin"]["relax_pressure"])
RUNS = gfconfig.preset_runs(config, PRESET)

THIN_TRAJ = expand(f"{RES}/sim/thin/P{{P}}_ramp.nc", P=PRESSURES)
RELAX_TRAJ = f"{RES}/sim/thin/P{RELAX_P}_relax.nc"
DEEP_TRAJ = expand(f"{RES}/sim/deep/{{run}}.nc", run=RUNS)
THIN_REDUCED = expand(f"{RES}/reduced/thin/P{{P}}_ramp.nc", P=PRESSURES)
RELAX_REDUCED = f"{RES}/reduced/thin/P{RELAX_P}_relax.nc"
DEEP_REDUCED = expand(f"{RES}/reduced/deep/{{run}}.nc", run=RUNS)
FITS = {name: f"{RES}/fits/{name}.json" for name in (
    "thin_thresholds", "order_parameter", "q_exponents", "viscosity",
    "gnu", "temperature", "deep_stress")}
FITS["thresholds"] = FITS["thin_thresholds"]
CONTINUUM = expand(f"{RES}/continuum/{{run}}.nc", run=RUNS)
FIGURES = [
    "geometry_thin", "geometry_deep", "hysteresis", "rho_vs_delta", "nu_T_vs_rho",
    "relaxation", "shear_vs_delta", "q_thin", "diagonal_stress", "viscosity_thin",
    "gnu_thin", "temperature", "deep_profiles", "deep_stress", "q_deep", "deep_rates",
    "deep_viscosity", "gnu_deep", "continuum_profiles",
]
FIGURE_FILES = expand(f"{RES}/figures/{{name}}.png", name=FIGURES)

STUDY_KNOBS = ["timestep", "skin", "window", "size", "protocol", "deep_length", "contact_model",
               "extremes"]
STUDY_FILES = expand(f"{RES}/study/{{knob}}.csv", knob=STUDY_KNOBS)
STUDY_RECOMMENDATION = f"{RES}/study/recommendation.json"
_STUDY_BASE = {"preset": FID, "engine": PRESET["engine"], "material": config["material"],
               "seed": config["seed"]}


def study_params(wildcards):
    """The study's --params of one knob: the protocol knob also gets the run behind
    the threshold claims as its base (so only it reruns when that run changes)."""
    extra = ({"thin_base": gfconfig.thin_threshold_protocol(config, PRESET)}
             if wildcards.knob == "protocol" else {})
    return gfconfig.to_json({**_STUDY_BASE, **extra})


wildcard_constraints:
    P=r"[0-9]+(\.[0-9]+)?",
    run="|".join(TABLE_ROWS),
    knob="|".join(STUDY_KNOBS),


# The engine's modules: everything in grainflow.dem but the benchmark tooling, so
# editing `grainflow bench` never reruns a simulation.
_BENCH_TOOLS = {"bench", "lammps", "lammps_data", "cli"}
ENGINE = ["_numba"] + sorted(f"dem.{path.stem}" for path in Path(gfconfig.__file__).parent.joinpath("dem").glob("*.py")
                             if path.stem not in _BENCH_TOOLS)


def code_hash(*subpackages):
    """Hash of the named grainflow subpackages' sources (a param: code edits rerun their rules)."""
    return _code_hash(subpackages)


def preset_json():
    """The resolved preset, for provenance in the report."""
    return gfconfig.to_json({"preset": PRESET, "config": config})


def _thin(kind):
    return lambda wildcards: gfconfig.to_json(
        gfconfig.thin_scene(config, PRESET, float(wildcards.P), kind))


def _deep(kind):
    return lambda wildcards: gfconfig.to_json(
        gfconfig.deep_scene(config, PRESET, TABLE_ROWS[wildcards.run], kind))


thin_prep_scene = _thin("thin_prep")
thin_ramp_scene = _thin("thin_ramp")
relax_scene = _thin("relax")
deep_prep_scene = _deep("deep_prep")
deep_run_scene = _deep("deep")

REDUCE_PARAMS = gfconfig.to_json(PRESET["reduce"])


def continuum_params(wildcards):
    """Model constants, the paper's D and the solver settings of one continuum solve."""
    theory = config["theory"]
    return gfconfig.to_json({
        # the stress state of our own MD run (plate or bed, the better determined), so the model is
        # tested against the system it describes; Table 1's value is shown beside it
        "run": wildcards.run, "sigma_yx": "measured",
        "D_paper": theory["D_paper"].get(wildcards.run),
        "rho_star": theory["rho_star"], "A": theory["A"], "delta_star": theory["delta_star"],
        "q_exponent": theory["q_exponent"], "mu_f": theory["mu_f"], **PRESET["continuum"]})


E_THIN = gfconfig.restitution_of(config["material"]["thin"])
E_DEEP = gfconfig.restitution_of(config["material"]["deep"])
GNU_PARAMS = gfconfig.to_json({"e_thin": E_THIN, "e_deep": E_DEEP, "nu_c": 0.82})
VISCOSITY_PARAMS = gfconfig.to_json({"e_thin": E_THIN})
TABLE_SIGMA = gfconfig.to_json({run: float(TABLE_ROWS[run]["minus_sigma_yx"]) for run in RUNS})
