"""Resolve the study configuration into the exact parameters of every job.

The workflow's ``common.smk`` calls these functions; they never read Snakemake
globals, so the same resolution runs in tests and by hand.  Inputs are the
plain dicts of ``config/config.yaml`` (``config``), of a preset
``config/fidelity/NAME.yaml`` (``preset``) and the rows of
``config/table1.tsv`` (``table``: a list of dicts).  Every resolved scene is a
JSON-ready dict in the shape of ``docs/interfaces.md``.
"""

import hashlib
import json
import math
from pathlib import Path

import yaml

PRESET_DIR = Path("config") / "fidelity"
SCHEMA_DIR = Path("workflow") / "schemas"

#: keys of a thin-layer ramp protocol (preset ``thin.ramp``)
RAMP_KEYS = ("delta_start", "delta_max", "delta_step", "delta_min",
             "settle_time", "sample_time", "sample_interval", "checkpoint_interval")


def preset_names(root="."):
    """Names of the presets found in ``config/fidelity/*.yaml``."""
    return sorted(p.stem for p in (Path(root) / PRESET_DIR).glob("*.yaml"))


def load_preset(name, root="."):
    """Read preset ``name`` from ``config/fidelity/NAME.yaml``; error names the choices."""
    path = Path(root) / PRESET_DIR / f"{name}.yaml"
    if not path.is_file():
        raise ValueError(f"fidelity = {name!r}: no such preset; allowed: "
                         f"{', '.join(preset_names(root)) or 'none found'} (files {PRESET_DIR}/NAME.yaml)")
    with open(path) as fh:
        preset = yaml.safe_load(fh)
    if not isinstance(preset, dict):
        raise ValueError(f"{path}: a preset must be a mapping, got {type(preset).__name__}")
    return preset


def read_table1(path):
    """Rows of Table 1 as dicts; empty cells become None."""
    import pandas as pd

    frame = pd.read_csv(path, sep="\t", dtype={"run": str})
    rows = []
    for record in frame.to_dict("records"):
        rows.append({k: (None if isinstance(v, float) and math.isnan(v) else v)
                     for k, v in record.items()})
    return rows


def fmt_pressure(P):
    """File-name form of a pressure: 40 -> '40', 22.5 -> '22.5'."""
    P = float(P)
    return str(int(P)) if P.is_integer() else repr(P)


def run_seed(base, name):
    """A seed per job, derived from the base seed and the job's name (stable across versions)."""
    digest = hashlib.sha256(f"{base}:{name}".encode()).hexdigest()
    return int(digest[:8], 16)


def _material(config, which):
    mat = dict(config["material"][which])
    mat.pop("polydispersity")
    return mat


def thin_ramp_protocol(config, preset, P):
    """The ramp of pressure ``P``: the preset's ramp with ``thin.ramp_overrides[P<P>]`` applied."""
    ramp = dict(preset["thin"]["ramp"])
    ramp.update(config["thin"]["ramp_overrides"].get(f"P{fmt_pressure(P)}", {}))
    return ramp


def thin_scene(config, preset, P, kind):
    """Resolved scene of a thin-layer job: ``kind`` in thin_prep, thin_ramp, relax."""
    geometry = dict(preset["thin"]["geometry"])
    geometry["polydispersity"] = config["material"]["thin"]["polydispersity"]
    geometry["P"] = float(P)
    if kind == "thin_prep":
        protocol = dict(preset["thin"]["prep"])
    elif kind == "thin_ramp":
        protocol = thin_ramp_protocol(config, preset, P)
    elif kind == "relax":
        protocol = dict(preset["thin"]["relax"])
    else:
        raise ValueError(f"thin scene kind = {kind!r}; allowed: thin_prep, thin_ramp, relax")
    # a preparation is shared by the ramp and the relaxation at one pressure
    seed_name = f"thin/P{fmt_pressure(P)}/{'prep' if kind == 'thin_prep' else kind}"
    return {"kind": kind, "seed": run_seed(config["seed"], seed_name), "geometry": geometry,
            "material": _material(config, "thin"), "engine": dict(preset["engine"]),
            "protocol": protocol}


def thin_threshold_protocol(config, preset):
    """The thin-layer run behind the threshold claims, as the study's protocol knob
    takes it for its base: size, preparation and ramp at the relax pressure
    (keys as :func:`grainflow.study.scales._thin`)."""
    P = float(config["thin"]["relax_pressure"])
    geometry = preset["thin"]["geometry"]
    ramp = thin_ramp_protocol(config, preset, P)
    return {"n_grains": int(geometry["n_grains"]), "Lx": float(geometry["Lx"]),
            "Ly": float(geometry["Ly"]), "P": P, "prep_time": float(preset["thin"]["prep"]["time"]),
            **{k: float(ramp[k]) for k in ("delta_start", "delta_max", "delta_min", "delta_step",
                                           "settle_time", "sample_time", "sample_interval")}}


def deep_geometry(config, preset, row):
    """Geometry of a Table 1 run at the preset's size scale.

    ``size_scale`` s multiplies the grain number; L_x and L_y scale with sqrt(s),
    L_x rounded to an even number (the plates are chains of diameter-2 grains).
    A force-driven run gets F_t = (-sigma_yx of Table 1) * L_x (docs/physics.md section 5).
    """
    s = float(preset["deep"]["size_scale"])
    Lx = max(4, 2 * round(float(row["Lx"]) * math.sqrt(s) / 2))
    geometry = {"run": row["run"], "n_grains": max(10, round(int(row["N"]) * s)), "Lx": float(Lx),
                "Ly": float(row["Ly"]) * math.sqrt(s),
                "polydispersity": config["material"]["deep"]["polydispersity"],
                "P_e": float(row["P_e"])}
    if row.get("V") is not None:
        geometry.update(drive="velocity", V=float(row["V"]))
    else:
        geometry.update(drive="force", F_t=float(row["minus_sigma_yx"]) * Lx)
    return geometry


def deep_scene(config, preset, row, kind):
    """Resolved scene of a deep-layer job: ``kind`` in deep_prep, deep."""
    geometry = deep_geometry(config, preset, row)
    if kind == "deep_prep":
        protocol = dict(preset["deep"]["prep"])
        # the preparation depends on the load, not on the drive
        geometry = {k: v for k, v in geometry.items() if k not in ("drive", "V", "F_t")}
    elif kind == "deep":
        protocol = dict(preset["deep"]["run"])
    else:
        raise ValueError(f"deep scene kind = {kind!r}; allowed: deep_prep, deep")
    return {"kind": kind, "seed": run_seed(config["seed"], f"deep/{row['run']}/{kind}"),
            "geometry": geometry, "material": _material(config, "deep"),
            "engine": dict(preset["engine"]), "protocol": protocol}


def preset_runs(config, preset):
    """Table 1 run ids of this study: ``deep.runs`` of the config, else the preset's."""
    return list(config["deep"]["runs"] or preset["deep"]["runs"])


def check_study(config, preset, table):
    """Cross-field checks the schemas cannot express; raise ValueError naming the field."""
    pressures = [float(p) for p in config["thin"]["pressures"]]
    if float(config["thin"]["relax_pressure"]) not in pressures:
        raise ValueError(f"thin.relax_pressure = {config['thin']['relax_pressure']}: must be one of "
                         f"thin.pressures = {config['thin']['pressures']}")
    names = [fmt_pressure(p) for p in pressures]
    for key in config["thin"]["ramp_overrides"]:
        if key[1:] not in names:
            raise ValueError(f"thin.ramp_overrides.{key}: no such pressure; allowed keys: "
                             f"{', '.join('P' + n for n in names)}")
    for P in pressures:
        ramp = thin_ramp_protocol(config, preset, P)
        where = f"ramp of P = {fmt_pressure(P)} (preset thin.ramp / thin.ramp_overrides)"
        if not ramp["delta_min"] <= ramp["delta_start"] < ramp["delta_max"]:
            raise ValueError(f"{where}: need delta_min <= delta_start < delta_max, got "
                             f"{ramp['delta_min']}, {ramp['delta_start']}, {ramp['delta_max']}")
        if ramp["delta_step"] > ramp["delta_max"] - ramp["delta_start"]:
            raise ValueError(f"{where}: delta_step = {ramp['delta_step']} exceeds the ramp range "
                             f"{ramp['delta_max'] - ramp['delta_start']:.6g}")
        if ramp["sample_interval"] > ramp["sample_time"]:
            raise ValueError(f"{where}: sample_interval = {ramp['sample_interval']} exceeds "
                             f"sample_time = {ramp['sample_time']}")
    ids = [row["run"] for row in table]
    if len(set(ids)) != len(ids):
        raise ValueError(f"deep.table: run ids must be unique, got {ids}")
    for run in preset_runs(config, preset):
        if run not in ids:
            raise ValueError(f"deep.runs / preset deep.runs: run {run!r} is not in Table 1; "
                             f"allowed: {', '.join(ids)}")
    for which in ("thin", "deep"):
        check_material(config["material"][which], preset["engine"]["dt"], f"material.{which}")
    check_pressures(config, preset, table)
    geometry = preset["thin"]["geometry"]
    if geometry["Lx"] % 2:
        raise ValueError(f"preset thin.geometry.Lx = {geometry['Lx']}: must be even "
                         "(plates are chains of diameter-2 grains)")
    # grains must fit: their total area below a loose packing of the box
    d2 = 1.0 + config["material"]["thin"]["polydispersity"] ** 2 / 12.0
    fill = geometry["n_grains"] * math.pi / 4 * d2 / (geometry["Lx"] * geometry["Ly"])
    if fill > 0.9:
        raise ValueError(f"preset thin.geometry: {geometry['n_grains']} grains in "
                         f"{geometry['Lx']} x {geometry['Ly']} fill {fill:.2f} of the box; "
                         "allowed at most 0.9")


def check_pressures(config, preset, table):
    """The scenes' soft-contact pressure limit, at config time: every thin pressure, and
    every deep run's bottom pressure (P_e + the bed's weight at the preset's size)."""
    from grainflow.scenes.config import bed_weight, check_soft_contact_pressure

    for P in config["thin"]["pressures"]:
        check_soft_contact_pressure(float(P), config["material"]["thin"]["k_n"], "thin.pressures: P")
    rows = {row["run"]: row for row in table}
    for run in preset_runs(config, preset):
        g = deep_geometry(config, preset, rows[run])
        check_soft_contact_pressure(g["P_e"] + bed_weight(g), config["material"]["deep"]["k_n"],
                                    f"deep run {run} (config/table1.tsv P_e = {g['P_e']:g} + the "
                                    f"bed's weight per length {bed_weight(g):.4g})")


def material_of(mat_config):
    """The engine's Material for a config entry (``polydispersity`` is geometry, not material)."""
    from grainflow.dem.material import material_from_config

    return material_from_config({k: v for k, v in mat_config.items() if k != "polydispersity"})


def restitution_of(mat_config):
    """Restitution coefficient of the mean pair (m_e = 1/2) of a material config entry."""
    return material_of(mat_config).restitution()


def check_material(mat_config, dt, where):
    """Refuse overdamped contacts and a dt that cannot resolve the shortest collision.

    The pairs range from two of the smallest grains (m_e = d_min^2/2) to a grain of the
    largest diameter on a plate grain of diameter 2 (mass 4).
    """
    try:
        material = material_of(mat_config)
        d_min = 1.0 - mat_config["polydispersity"] / 2
        d_max = 1.0 + mat_config["polydispersity"] / 2
        material.check_underdamped(d_max ** 2 * 4.0 / (d_max ** 2 + 4.0))
        t_c = material.collision_time(d_min ** 2 / 2)
    except ValueError as err:
        raise ValueError(f"{where}: {err}") from None
    if dt > t_c / 10:
        raise ValueError(f"{where} with preset engine.dt = {dt}: the shortest collision lasts "
                         f"t_c = {t_c:.4g}; allowed dt <= t_c/10 = {t_c / 10:.4g}")


def to_json(obj):
    """Canonical JSON (sorted keys) of a resolved scene or parameter set."""
    return json.dumps(obj, sort_keys=True, separators=(",", ":"))


def _schema_errors(data, schema_name, root, where):
    """ValueError naming the field of the first schema violation of ``data``."""
    import jsonschema

    with open(Path(root) / SCHEMA_DIR / schema_name) as fh:
        schema = yaml.safe_load(fh)
    validator = jsonschema.Draft202012Validator(schema)
    errors = sorted(validator.iter_errors(data), key=lambda e: list(e.absolute_path))
    if errors:
        err = errors[0]
        field = ".".join(str(p) for p in err.absolute_path) or "(top level)"
        raise ValueError(f"{where}: field {field}: {err.message}")


def validate_study(config, preset, table, root="."):
    """Every check the workflow makes before any job: schemas, then cross-field rules.

    Raises ValueError naming the file, the field and what is allowed.  The
    workflow runs the same schemas through ``snakemake.utils.validate``.
    """
    _schema_errors(config, "config.schema.yaml", root, "config/config.yaml")
    _schema_errors(preset, "fidelity.schema.yaml", root, f"preset {config.get('fidelity')}")
    for i, row in enumerate(table):
        clean = {k: v for k, v in row.items() if v is not None}
        _schema_errors(clean, "table1.schema.yaml", root, f"Table 1 row {i + 1} ({row.get('run')})")
    check_study(config, preset, table)
