# Helpers shared by the stage files: the preset, Table 1, file lists and the
# resolved parameters each rule gets as params (so Snakemake's params trigger
# reruns exactly what a change touches). The resolution itself lives in
# grainflow.config; nothing here reads a produced file, so --dry-run resolves.
import json
import os
import sys

from grainflow import config as gfconfig
from grainflow import paper
from grainflow.io.provenance import config_hash, stage_hash
from grainflow.study.driver import PARALLEL_KNOBS

# Jobs call the `grainflow` command of the Python running Snakemake, even when
# its virtual environment is not activated (a conda env, when used, comes first).
envvars:
    "PATH",


_search_path = os.environ["PATH"]
os.environ.update(PATH=os.pathsep.join([os.path.dirname(sys.executable), _search_path]))

# Every check before any job, in grainflow.config: the schemas of config.yaml, the
# preset and Table 1, the checks spanning them, and every job's scene through the
# one gate (grainflow.scenes.config). A refusal is one line: file, field, value,
# what is allowed (no traceback into this file).
try:
    PRESET, _TABLE, _VARIANTS = gfconfig.load_study(config)
except (ValueError, OSError) as _err:
    sys.exit(f"grainflow: config refused: {_err}")

TABLE1 = config["deep"]["table"]
# every deep run, Table 1's and the variants' (config/deep_variants.tsv: a base row, overrides)
TABLE_ROWS = gfconfig.deep_rows(_TABLE, _VARIANTS)
TABLE1_RUNS = [row["run"] for row in _TABLE]

FID = PRESET["name"]
RES = f"results/{FID}"
ENV = "../envs/grainflow.yaml"
THREADS = PRESET["threads"]
RUNTIME = PRESET["runtime"]
# Scheduling order among ready jobs (higher first): the deep chains are the longest path
# (prep, run, reduce, continuum, fits, report), so they start before the thin ramps and
# the study knobs, which fill the other cores around them.
PRIORITY = {"deep": 20, "thin": 10}

PRESSURES = [gfconfig.fmt_pressure(p) for p in config["thin"]["pressures"]]
RELAX_P = gfconfig.fmt_pressure(config["thin"]["relax_pressure"])
RUNS = gfconfig.preset_runs(config, PRESET)
# the sensitivity set: its variants and their bases (report's deep section, target `sensitivity`)
SENSITIVITY = gfconfig.preset_sensitivity(config, PRESET)
SENS_RUNS = gfconfig.sensitivity_runs(config, PRESET, TABLE_ROWS)

# the first ramp of every pressure (every thin figure and fit), then the further seeds of
# preset thin.seeds (the fits whose constants one ramp determines: their spread is the error)
THIN_TRAJ = expand(f"{RES}/sim/thin/{{ramp}}_ramp.nc", ramp=gfconfig.thin_ramp_ids(config, PRESET, "first"))
RELAX_TRAJ = f"{RES}/sim/thin/P{RELAX_P}_relax.nc"
DEEP_TRAJ = expand(f"{RES}/sim/deep/{{run}}.nc", run=RUNS)
THIN_REDUCED = expand(f"{RES}/reduced/thin/{{ramp}}_ramp.nc", ramp=gfconfig.thin_ramp_ids(config, PRESET, "first"))
THIN_SEEDS_REDUCED = expand(f"{RES}/reduced/thin/{{ramp}}_ramp.nc",
                            ramp=gfconfig.thin_ramp_ids(config, PRESET, "more"))
RELAX_REDUCED = f"{RES}/reduced/thin/P{RELAX_P}_relax.nc"
DEEP_REDUCED = expand(f"{RES}/reduced/deep/{{run}}.nc", run=RUNS)
FITS = {name: f"{RES}/fits/{name}.json" for name in (
    "thin_thresholds", "order_parameter", "q_exponents", "viscosity",
    "gnu", "temperature", "deep_stress")}
FITS["thresholds"] = FITS["thin_thresholds"]
CONTINUUM = expand(f"{RES}/continuum/{{run}}.nc", run=RUNS)
SENS_REDUCED = expand(f"{RES}/reduced/deep/{{run}}.nc", run=SENS_RUNS)
SENS_CONTINUUM = expand(f"{RES}/continuum/{{run}}.nc", run=SENS_RUNS)
# the LAMMPS numbers the sensitivity table shows beside ours (not the paper's: their source is in the file)
LAMMPS_REFERENCE = "docs/lammps_reference.yaml"
# the measured causes of the disagreements with the paper (named in those claims' why)
CLAIM_CAUSES = "docs/claim_causes.yaml"
# One row per figure (figures.smk makes plot_NAME from each): its report category and
# the inputs it hands to `grainflow plot NAME` (option name -> files), in option order.
FIGURE_TABLE = {
    "geometry_thin": ("Geometry", {"trajectories": THIN_TRAJ}),
    "geometry_deep": ("Geometry", {"trajectories": DEEP_TRAJ}),
    "hysteresis": ("Thin layer", {"reduced": THIN_REDUCED, "fits": [FITS["thin_thresholds"]]}),
    "rho_vs_delta": ("Thin layer", {"reduced": THIN_REDUCED, "fits": [FITS["order_parameter"]]}),
    "nu_T_vs_rho": ("Thin layer", {"reduced": THIN_REDUCED}),
    "relaxation": ("Thin layer", {"reduced": RELAX_REDUCED}),
    "shear_vs_delta": ("Thin layer", {"reduced": THIN_REDUCED}),
    "q_thin": ("Thin layer", {"reduced": THIN_REDUCED, "fits": [FITS["q_exponents"]]}),
    "diagonal_stress": ("Thin layer", {"reduced": THIN_REDUCED}),
    "viscosity_thin": ("Thin layer", {"reduced": THIN_REDUCED, "fits": [FITS["viscosity"]]}),
    "gnu_thin": ("Thin layer", {"reduced": THIN_REDUCED, "fits": [FITS["gnu"]]}),
    "temperature": ("Thin layer", {"reduced": THIN_REDUCED, "fits": [FITS["temperature"]]}),
    "deep_profiles": ("Deep layer", {"reduced": DEEP_REDUCED}),
    "deep_stress": ("Deep layer", {"reduced": DEEP_REDUCED}),
    "q_deep": ("Deep layer", {"reduced": DEEP_REDUCED, "fits": [FITS["q_exponents"]]}),
    "deep_rates": ("Deep layer", {"reduced": DEEP_REDUCED, "fits": [FITS["viscosity"], FITS["deep_stress"]]}),
    "deep_viscosity": ("Deep layer", {"reduced": DEEP_REDUCED}),
    "gnu_deep": ("Deep layer", {"reduced": DEEP_REDUCED, "fits": [FITS["gnu"]]}),
    "continuum_profiles": ("Continuum", {"continuum": CONTINUUM}),
}
FIGURES = list(FIGURE_TABLE)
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


def study_threads(wildcards):
    """Cores of one knob's job: the knobs whose runs are independent (PARALLEL_KNOBS of
    grainflow.study.driver: the protocol knob's ramps) take every core of the invocation
    (their job runs that many processes side by side), the others the preset's engine
    threads."""
    return workflow.cores if wildcards.knob in PARALLEL_KNOBS else THREADS


wildcard_constraints:
    P=gfconfig.PRESSURE_PATTERN,
    ramp=gfconfig.RAMP_PATTERN,
    run="|".join(TABLE_ROWS),
    knob="|".join(STUDY_KNOBS),


def figure_options(keys):
    """The params function giving a figure rule's `--KEY FILES...` options for its input
    ``keys``, bound now (a rule's shell command is formatted when its job runs)."""

    def options(wildcards, input):
        return " ".join(f"--{key} " + (input[key] if isinstance(input[key], str) else " ".join(input[key]))
                        for key in keys)

    return options


def code_of(stage):
    """Hash of the code a stage runs (grainflow.io.provenance.CODE_OF; a param: code edits
    rerun exactly the rules of the stages they touch)."""
    return stage_hash(stage)


def preset_json():
    """The resolved preset, for provenance in the report."""
    return gfconfig.to_json({"preset": PRESET, "config": config})


def _thin(kind):
    return lambda wildcards: gfconfig.to_json(
        gfconfig.thin_scene(config, PRESET, gfconfig.parse_pressure(wildcards.P), kind))


def _thin_ramp(kind):
    """The scene of a job of one thin ramp (wildcard ``ramp``: its pressure and seed)."""
    def scene(wildcards):
        P, seed = gfconfig.parse_ramp(wildcards.ramp)
        return gfconfig.to_json(gfconfig.thin_scene(config, PRESET, P, kind, seed=seed))
    return scene


def _deep(kind):
    return lambda wildcards: gfconfig.to_json(
        gfconfig.deep_scene(config, PRESET, TABLE_ROWS[wildcards.run], kind))


thin_prep_scene = _thin_ramp("thin_prep")
thin_ramp_scene = _thin_ramp("thin_ramp")
relax_scene = _thin("relax")
deep_prep_scene = _deep("deep_prep")
deep_run_scene = _deep("deep")

REDUCE_PARAMS = gfconfig.to_json(PRESET["reduce"])


# The continuum solve's constants: the paper's calibration with config.yaml `theory` applied.
CALIBRATION = paper.calibration(config.get("theory"))


def continuum_params(wildcards):
    """Model constants, the paper's D and the solver settings of one continuum solve."""
    return gfconfig.to_json({
        # the stress state of our own MD run (plate or bed, the better determined), so the model is
        # tested against the system it describes; Table 1's value is shown beside it
        "run": wildcards.run, "sigma_yx": "measured",
        "D_paper": paper.D_FIT.get(TABLE_ROWS[wildcards.run].get("base", wildcards.run)),
        **CALIBRATION, **PRESET["continuum"]})


E_THIN = gfconfig.restitution_of(config["material"]["thin"])
E_DEEP = gfconfig.restitution_of(config["material"]["deep"])
GNU_PARAMS = gfconfig.to_json({"e_thin": E_THIN, "e_deep": E_DEEP, "nu_c": paper.NU_C})
VISCOSITY_PARAMS = gfconfig.to_json({"e_thin": E_THIN})
TABLE_SIGMA = gfconfig.to_json({run: float(TABLE_ROWS[run]["minus_sigma_yx"]) for run in RUNS})
# What every figure and the report are told about the study: what was asked for, and
# Table 1's -sigma_yx of every run (the paper's values drawn and judged beside ours).
FIGURE_PARAMS = gfconfig.to_json({
    "pressures": PRESSURES, "relax_pressure": RELAX_P, "runs": RUNS, "preset": FID,
    "sigma_yx_table1": {run: float(TABLE_ROWS[run]["minus_sigma_yx"]) for run in TABLE1_RUNS}})
# The report is also told the sensitivity set: each variant, its base, what it changes.
REPORT_PARAMS = gfconfig.to_json({**json.loads(FIGURE_PARAMS), "sensitivity": [
    {k: TABLE_ROWS[run][k] for k in ("run", "base", "overrides", "what")} for run in SENSITIVITY]})


# Reference results kept in the repository (grainflow.report.reference): reference/PRESET/.
REFERENCE_ROOT = "reference"


def study_config_hash(name):
    """Hash of the resolved preset ``name`` with this config: what a reference of that preset
    was made from (the report marks a reference made from another config stale)."""
    cfg = {**config, "fidelity": name}
    preset, _, _ = gfconfig.load_study(cfg)
    return config_hash(json.loads(gfconfig.to_json({"preset": preset, "config": cfg})))


def _reference_presets():
    """Presets with a reference folder that this checkout also defines."""
    root = os.path.join(REFERENCE_ROOT)
    if not os.path.isdir(root):
        return []
    return sorted(n for n in os.listdir(root) if os.path.isfile(os.path.join(root, n, "summary.json"))
                  and os.path.isfile(os.path.join("config", "fidelity", f"{n}.yaml")))


REFERENCE_PRESETS = _reference_presets()

# the report reruns when a reference changes (its summary's hash is a param)
REFERENCE_PARAMS = gfconfig.to_json({
    "config": {n: study_config_hash(n) for n in REFERENCE_PRESETS},
    "summary": {n: config_hash(json.load(open(os.path.join(REFERENCE_ROOT, n, "summary.json"))))
                for n in REFERENCE_PRESETS}})
