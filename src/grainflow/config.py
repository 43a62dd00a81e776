"""Resolve the study configuration into the exact parameters of every job.

The workflow's ``common.smk`` calls these functions; they never read Snakemake
globals, so the same resolution runs in tests and by hand.  Inputs are the
plain dicts of ``config/config.yaml`` (``config``), of a preset
``config/fidelity/NAME.yaml`` (``preset``), the rows of
``config/table1.tsv`` (``table``: a list of dicts) and those of the deep
variants table ``config/deep_variants.tsv`` (``variants``: runs made from a
Table 1 row by stated overrides, :func:`read_variants`).  Every scene comes out of
the one gate, :func:`grainflow.scenes.config.resolve_scene`, validated and
JSON-ready in the shape of ``docs/interfaces.md``; :func:`validate_study` runs
every check before any job and refuses bad input in one line naming the file,
the field, the value and what is allowed.  Pressures are written and read back
one way: :func:`fmt_pressure`, :func:`parse_pressure`.
"""

import csv
import hashlib
import json
import math
import re
from decimal import Decimal
from pathlib import Path

import yaml

PRESET_DIR = Path("config") / "fidelity"
SCHEMA_DIR = Path("workflow") / "schemas"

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


#: the {P} of file names and constant keys (the workflow's wildcard constraint)
PRESSURE_PATTERN = r"[0-9]+(\.[0-9]+)?"


def fmt_pressure(P):
    """The one written form of a pressure, in file names and keys: 40 -> '40',
    22.5 -> '22.5', 0.001 -> '0.001' (plain decimals, never an exponent)."""
    P = float(P)
    if not (math.isfinite(P) and P > 0):
        raise ValueError(f"pressure P = {P!r} out of range: allowed a finite number > 0")
    return format(Decimal(repr(P)).normalize(), "f")


def parse_pressure(text):
    """The pressure a name writes, as :func:`fmt_pressure` wrote it: '40' -> 40,
    'P22.5' -> 22.5, 'P22.5_ramp.nc' (a file name, a directory allowed) -> 22.5.
    Whole pressures come back as int, so they print as they are written."""
    name = Path(str(text)).name
    match = re.fullmatch(rf"P?({PRESSURE_PATTERN})(_.*)?", name)
    if not match:
        raise ValueError(f"{text!r} does not name a pressure: allowed P<P>[_...] with P as "
                         f"{PRESSURE_PATTERN}, e.g. P40_ramp.nc, P22.5")
    value = float(match.group(1))
    return int(value) if value.is_integer() else value


def run_seed(base, name):
    """A seed per job, derived from the base seed and the job's name (stable across versions)."""
    digest = hashlib.sha256(f"{base}:{name}".encode()).hexdigest()
    return int(digest[:8], 16)


#: how a thin ramp's file name writes its seed, after the pressure: P40 (the first), P40_seed2, ...
SEED_TAG = "_seed"
#: a thin ramp id: the pressure, then the seed for the second and later ramps of a pressure
RAMP_PATTERN = rf"P{PRESSURE_PATTERN}({SEED_TAG}([2-9]|[1-9][0-9]+))?"


def thin_seeds(preset):
    """The preset's independent thin ramps per pressure (``thin.seeds``, default 1): each its
    own preparation and seed, so that the constants one ramp determines get their spread."""
    n = preset["thin"].get("seeds", 1)
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise ValueError(f"preset {preset.get('name', '?')} thin.seeds = {n!r} out of range: "
                         "allowed an integer >= 1")
    return n


def ramp_id(P, seed=1):
    """The id of the ``seed``-th ramp at pressure ``P`` (file names {id}_prep.npz, {id}_ramp.nc):
    P<P> for the first, P<P>_seed<k> for the k-th."""
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 1:
        raise ValueError(f"ramp seed = {seed!r} out of range: allowed an integer >= 1")
    return f"P{fmt_pressure(P)}" + (f"{SEED_TAG}{seed}" if seed > 1 else "")


def parse_ramp(ramp):
    """(pressure, seed) of a ramp id written by :func:`ramp_id`."""
    if not re.fullmatch(RAMP_PATTERN, str(ramp)):
        raise ValueError(f"ramp id = {ramp!r}: allowed P<P> or P<P>{SEED_TAG}<k> (k >= 2), e.g. P40, "
                         f"P40{SEED_TAG}2")
    head, _, seed = str(ramp).partition(SEED_TAG)
    return parse_pressure(head), int(seed) if seed else 1


def thin_ramp_ids(config, preset, seeds=None):
    """Ids of the thin ramps, pressure by pressure: the first ramp of every pressure
    (``seeds`` = "first"), the further seeds only ("more"), or all (None)."""
    if seeds not in (None, "first", "more"):
        raise ValueError(f"seeds = {seeds!r}: allowed None, 'first', 'more'")
    first, last = 2 if seeds == "more" else 1, 1 if seeds == "first" else thin_seeds(preset)
    return [ramp_id(P, k) for k in range(first, last + 1) for P in config["thin"]["pressures"]]


def thin_ramp_protocol(config, preset, P):
    """The ramp of pressure ``P``: the preset's ramp with ``thin.ramp_overrides[P<P>]`` applied."""
    ramp = dict(preset["thin"]["ramp"])
    ramp.update(config["thin"]["ramp_overrides"].get(f"P{fmt_pressure(P)}", {}))
    return ramp


def _resolve(job, sources, kind, seed, geometry, material, engine, protocol, overrides):
    """:func:`grainflow.scenes.config.resolve_scene`, its refusal restated as one
    line naming the config field the bad value came from (``sources``: scene
    section or ``section.key`` -> where it is set)."""
    from grainflow.scenes.config import SceneError, resolve_scene

    try:
        return resolve_scene(kind, seed, geometry, material, engine, protocol, overrides)
    except SceneError as err:
        field = err.field or ""
        section, _, key = field.partition(".")
        if field in sources:
            where = sources[field]
        elif section in sources:
            where = sources[section] + (f".{key}" if key else "")
        else:
            where = "scene"
        raise ValueError(f"{where} ({job}): {err}") from None


def thin_scene(config, preset, P, kind, overrides=None, seed=1):
    """Resolved, validated scene of a thin-layer job: ``kind`` in thin_prep, thin_ramp,
    relax, at pressure ``P``; ``overrides`` ({section: {key: value}}) applied last;
    ``seed`` the ramp's index at its pressure (:func:`ramp_id`: its own random seed)."""
    name, thin = preset.get("name", "?"), preset["thin"]
    protocols = {"thin_prep": ("prep", thin["prep"]), "relax": ("relax", thin["relax"]),
                 "thin_ramp": ("ramp", thin_ramp_protocol(config, preset, P))}
    if kind not in protocols:
        raise ValueError(f"thin scene kind = {kind!r}; allowed: {', '.join(protocols)}")
    section, protocol = protocols[kind]
    key = f"P{fmt_pressure(P)}"
    sources = {"geometry": f"preset {name} thin.geometry", "geometry.P": "config thin.pressures",
               "geometry.polydispersity": "config material.thin.polydispersity",
               "material": "config material.thin", "engine": f"preset {name} engine",
               "protocol": f"preset {name} thin.{section}"}
    if kind == "thin_ramp":
        sources.update({f"protocol.{k}": f"config thin.ramp_overrides.{key}.{k}"
                        for k in config["thin"]["ramp_overrides"].get(key, {})})
    # a preparation is shared by the ramp and the relaxation at one pressure
    seed_name = f"thin/{ramp_id(P, seed)}/{'prep' if kind == 'thin_prep' else kind}"
    return _resolve(f"thin {kind} job at P = {fmt_pressure(P)}", sources, kind,
                    run_seed(config["seed"], seed_name), {**thin["geometry"], "P": float(P)},
                    config["material"]["thin"], preset["engine"], protocol, overrides)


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


#: fewest grains and narrowest box a scaled deep run may have
MIN_DEEP_GRAINS, MIN_DEEP_LX = 10, 4


def deep_geometry(config, preset, row):
    """Geometry of a Table 1 run at the preset's size scale.

    ``size_scale`` s multiplies the grain number; L_x and L_y scale with sqrt(s),
    L_x rounded to an even number (the plates are chains of diameter-2 grains).
    ``width_scale`` w (optional, default 1) then narrows the box alone: L_x x w, rounded
    to an even number, and the grain number with the L_x so had, so the bed keeps its
    depth (a cheaper run of the same layer, not a shallower one).
    A force-driven run gets F_t = (-sigma_yx of Table 1) * L_x (docs/physics.md section 5).
    An odd L_x in the table, and a scale leaving fewer than 10 grains or L_x < 4,
    are refused.
    """
    table = config.get("deep", {}).get("table", "Table 1")
    where = f"{table} run {row['run']}"
    if float(row["Lx"]) % 2:
        raise ValueError(f"{where}: Lx = {row['Lx']:g}: allowed an even number (the plates are "
                         "chains of diameter-2 grains)")
    s = float(preset["deep"]["size_scale"])
    w = float(preset["deep"].get("width_scale", 1.0))
    Lx_sized = 2 * round(float(row["Lx"]) * math.sqrt(s) / 2)
    Lx = 2 * round(Lx_sized * w / 2)
    n_grains = round(int(row["N"]) * s * Lx / Lx_sized) if Lx_sized else 0
    if n_grains < MIN_DEEP_GRAINS or Lx < MIN_DEEP_LX:
        raise ValueError(f"preset deep.size_scale = {s:g}, deep.width_scale = {w:g} make {where} "
                         f"{n_grains} grains in L_x = {Lx}: allowed at least {MIN_DEEP_GRAINS} grains "
                         f"and L_x >= {MIN_DEEP_LX}; raise size_scale or width_scale")
    geometry = {"run": row["run"], "n_grains": n_grains, "Lx": float(Lx),
                "Ly": float(row["Ly"]) * math.sqrt(s), "P_e": float(row["P_e"])}
    if row.get("V") is not None:
        geometry.update(drive="velocity", V=float(row["V"]))
    else:
        geometry.update(drive="force", F_t=float(row["minus_sigma_yx"]) * Lx)
    return geometry


#: columns of the deep variants table (config ``deep.variants``), in order
VARIANT_COLUMNS = ("run", "base", "overrides", "what")
#: a variant's run id: letters and digits, words joined by single underscores
VARIANT_ID = r"[A-Za-z0-9]+(_[A-Za-z0-9]+)*"


def read_variants(path):
    """Rows of a deep variants table (``deep.variants``, config/deep_variants.tsv) as
    dicts {run, base, overrides, what}, ``overrides`` parsed from its JSON
    ({section: {key: value}}, empty cell: none).  Lines starting with ``#`` are
    comments.  Raises ValueError, one line naming the file, the run and the field."""
    with open(path, newline="") as fh:
        lines = [cells for cells in csv.reader(fh, delimiter="\t", quoting=csv.QUOTE_NONE)
                 if cells and any(c.strip() for c in cells) and not cells[0].startswith("#")]
    if not lines or tuple(c.strip() for c in lines[0]) != VARIANT_COLUMNS:
        got = ", ".join(lines[0]) if lines else "none"
        raise ValueError(f"{path}: columns {got}: allowed exactly {', '.join(VARIANT_COLUMNS)} "
                         "(tab-separated)")
    rows = []
    for i, cells in enumerate(lines[1:], 2):
        run = cells[0].strip() or f"row {i - 1}"
        if len(cells) != len(VARIANT_COLUMNS):
            raise ValueError(f"{path} run {run}: {len(cells)} cells: allowed {len(VARIANT_COLUMNS)} "
                             f"({', '.join(VARIANT_COLUMNS)}, tab-separated)")
        row = dict(zip(VARIANT_COLUMNS, (c.strip() for c in cells)))
        try:
            row["overrides"] = json.loads(row["overrides"] or "{}")
        except json.JSONDecodeError as err:
            raise ValueError(f"{path} run {run}: overrides = {_short(row['overrides'])}: not JSON "
                             f"({err.msg} at character {err.pos + 1}); allowed a JSON object "
                             "{section: {key: value}}") from None
        rows.append(row)
    return rows


def _variant_keys():
    """section -> the keys a variant may override: those of a deep preparation's or
    run's scene (grainflow.scenes.config), the run id aside."""
    from grainflow.scenes.config import ENGINE, GEOMETRY, MATERIAL, PROTOCOL

    return {"geometry": sorted((set(GEOMETRY["deep_prep"]) | set(GEOMETRY["deep"])) - {"run"}),
            "material": sorted(MATERIAL), "engine": sorted(ENGINE),
            "protocol": sorted(set(PROTOCOL["deep_prep"]) | set(PROTOCOL["deep"]))}


def check_variants(variants, table, where):
    """Refuse a variants table (rows of :func:`read_variants`) whose run id is malformed,
    repeated or a Table 1 id, whose base is not a Table 1 run, whose overrides name an
    unknown section or key, or whose ``what`` is empty; one line naming ``where`` (the
    file), the run and the field.  Values are checked by the scene gate."""
    ids = [row["run"] for row in table]
    seen = set()
    allowed = _variant_keys()
    for row in variants:
        run = row["run"]
        at = f"{where} run {run or '?'}"
        if not re.fullmatch(VARIANT_ID, run):
            raise ValueError(f"{at}: run = {run!r}: allowed letters and digits joined by single "
                             "underscores, e.g. P10V5_heavy")
        if run in ids or run in seen:
            raise ValueError(f"{at}: run = {run!r} is already a {'Table 1 run' if run in ids else 'variant'}"
                             ": allowed a new id")
        seen.add(run)
        if row["base"] not in ids:
            raise ValueError(f"{at}: base = {row['base']!r} is not a Table 1 run; allowed: "
                             f"{', '.join(ids)}")
        overrides = row["overrides"]
        if not isinstance(overrides, dict):
            raise ValueError(f"{at}: overrides = {_short(overrides)}: allowed a JSON object "
                             "{section: {key: value}}")
        for section, changes in overrides.items():
            if section not in allowed:
                raise ValueError(f"{at}: overrides.{section}: unknown section; allowed "
                                 f"{', '.join(allowed)}")
            if not isinstance(changes, dict):
                raise ValueError(f"{at}: overrides.{section} = {_short(changes)}: allowed a JSON "
                                 "object {key: value}")
            for key in changes:
                if key not in allowed[section]:
                    raise ValueError(f"{at}: overrides.{section}.{key}: unknown key; allowed "
                                     f"{', '.join(allowed[section])}")
        if not row["what"]:
            raise ValueError(f"{at}: what is empty: allowed one sentence saying what the variant changes")


def load_variants(config, table, root="."):
    """The checked rows of the study's variants table (config ``deep.variants``; none
    when the key is absent or empty)."""
    path = config["deep"].get("variants")
    if not path:
        return []
    if not (Path(root) / path).is_file():
        raise ValueError(f"deep.variants = {path!r}: no such file")
    variants = read_variants(Path(root) / path)
    check_variants(variants, table, path)
    return variants


def deep_rows(table, variants=()):
    """run id -> row of every deep run: Table 1's rows, and each variant as its base's
    row under its own id, with ``base``, ``overrides`` and ``what`` added."""
    rows = {row["run"]: row for row in table}
    for v in variants:
        rows[v["run"]] = {**rows[v["base"]], "run": v["run"], "base": v["base"],
                          "overrides": v["overrides"], "what": v["what"]}
    return rows


#: geometry overrides that are per box, not per length: a variant states them at its table
#: row's L_x and they scale with the L_x a preset gives the box (size and width scales)
PER_BOX_OVERRIDES = ("top_plate_mass", "F_t")


def _variant_overrides(row, kind):
    """The overrides of a variant row that the scene of ``kind`` has keys for (a
    preparation has no drive and no run protocol), {section: {key: value}}."""
    from grainflow.scenes.config import GEOMETRY, PROTOCOL

    known = {"geometry": GEOMETRY[kind], "protocol": PROTOCOL[kind]}
    out = {}
    for section, changes in row.get("overrides", {}).items():
        kept = {k: v for k, v in changes.items() if section not in known or k in known[section]}
        if kept:
            out[section] = kept
    return out


def deep_scene(config, preset, row, kind, overrides=None):
    """Resolved, validated scene of a deep-layer job: ``kind`` in deep_prep, deep;
    ``row`` a Table 1 row or a variant's (:func:`deep_rows`: its overrides apply to
    every job whose scene has the key, its seed follows its own run id);
    ``overrides`` ({section: {key: value}}) applied last."""
    name = preset.get("name", "?")
    geometry = deep_geometry(config, preset, row)
    if kind == "deep_prep":
        protocol, section = preset["deep"]["prep"], "prep"
        # the preparation depends on the load, not on the drive
        geometry = {k: v for k, v in geometry.items() if k not in ("drive", "V", "F_t")}
    elif kind == "deep":
        protocol, section = preset["deep"]["run"], "run"
    else:
        raise ValueError(f"deep scene kind = {kind!r}; allowed: deep_prep, deep")
    at = f"{config['deep']['table']} run {row.get('base', row['run'])}"
    if "base" in row:
        at += f" (base of variant {row['run']})"
    scaled = f"(x preset {name} deep.size_scale)"
    widened = f"(x preset {name} deep.size_scale and deep.width_scale)"
    sources = {"geometry": at, "geometry.n_grains": f"{at} N {widened}",
               "geometry.Lx": f"{at} Lx {widened}", "geometry.Ly": f"{at} Ly {scaled}",
               "geometry.P_e": f"{at} P_e", "geometry.V": f"{at} V",
               "geometry.F_t": f"{at} minus_sigma_yx (x L_x)",
               "geometry.polydispersity": "config material.deep.polydispersity",
               "material": "config material.deep", "engine": f"preset {name} engine",
               "protocol": f"preset {name} deep.{section}"}
    changes = _variant_overrides(row, kind)
    width = geometry["Lx"] / float(row["Lx"])
    # the overrides that scale with the box, where the box is not the row's
    per_box = [k for k in changes.get("geometry", {}) if k in PER_BOX_OVERRIDES] if width != 1.0 else []
    for k in per_box:
        if changes["geometry"][k] is not None:
            changes["geometry"][k] = changes["geometry"][k] * width
    if "base" in row:
        at = f"{config['deep']['variants']} run {row['run']}"
        sources.update({f"{s}.{k}": f"{at} overrides.{s}.{k}" for s, c in changes.items() for k in c})
        sources.update({f"geometry.{k}": f"{at} overrides.geometry.{k} (x L_x / {row['Lx']:g})"
                        for k in per_box})
        sources.update({s: f"{at} overrides.{s} over {sources[s]}" for s in changes})
    for section, values in (overrides or {}).items():
        changes[section] = {**changes.get(section, {}), **values}
    return _resolve(f"deep {kind} job of run {row['run']}", sources, kind,
                    run_seed(config["seed"], f"deep/{row['run']}/{kind}"), geometry,
                    config["material"]["deep"], preset["engine"], protocol, changes)


def chosen_runs(config, preset):
    """Deep run ids of this study (Table 1 runs or variants), and the field they
    come from: ``deep.runs`` of the config, else the preset's."""
    if config["deep"]["runs"]:
        return list(config["deep"]["runs"]), "deep.runs"
    return list(preset["deep"]["runs"]), f"preset {preset['name']} deep.runs"


def preset_runs(config, preset):
    """Deep run ids of this study (:func:`chosen_runs`)."""
    return chosen_runs(config, preset)[0]


def chosen_sensitivity(config, preset):
    """Variant ids of the study's sensitivity set, and the field they come from:
    ``deep.sensitivity`` of the config (null: the preset's, absent there: none)."""
    chosen = config["deep"].get("sensitivity")
    if chosen is not None:
        return list(chosen), "deep.sensitivity"
    return list(preset["deep"].get("sensitivity") or []), f"preset {preset['name']} deep.sensitivity"


def preset_sensitivity(config, preset):
    """Variant ids of the study's sensitivity set (:func:`chosen_sensitivity`)."""
    return chosen_sensitivity(config, preset)[0]


def sensitivity_runs(config, preset, rows):
    """The runs the sensitivity set compares: each variant of :func:`preset_sensitivity`
    and its base, bases first (``rows``: :func:`deep_rows`)."""
    variants = preset_sensitivity(config, preset)
    bases = [rows[v]["base"] for v in variants]
    return list(dict.fromkeys(bases + variants))


def check_study(config, preset, table, variants=()):
    """The checks that span fields or files (the config, the preset, Table 1, the
    variants table); raise ValueError naming the field.  A scene's own values are
    checked by the gate (:func:`study_scenes`)."""
    pressures = [float(p) for p in config["thin"]["pressures"]]
    names = []
    for i, P in enumerate(config["thin"]["pressures"]):
        try:
            names.append(fmt_pressure(P))
        except ValueError as err:
            raise ValueError(f"thin.pressures.{i}: {err}") from None
    if len(set(names)) != len(names):
        raise ValueError(f"thin.pressures = {config['thin']['pressures']}: two pressures share the "
                         f"file name P<P>: allowed distinct values")
    if float(config["thin"]["relax_pressure"]) not in pressures:
        raise ValueError(f"thin.relax_pressure = {config['thin']['relax_pressure']}: must be one of "
                         f"thin.pressures = {config['thin']['pressures']}")
    for key in config["thin"]["ramp_overrides"]:
        if key[1:] not in names:
            raise ValueError(f"thin.ramp_overrides.{key}: no such pressure; allowed keys: "
                             f"{', '.join('P' + n for n in names)}")
    ids = [row["run"] for row in table]
    if len(set(ids)) != len(ids):
        raise ValueError(f"{config['deep']['table']}: run ids must be unique, got {ids}")
    names = [v["run"] for v in variants]
    runs, field = chosen_runs(config, preset)
    for i, run in enumerate(runs):
        if run not in ids + names:
            raise ValueError(f"{field}.{i} = {run!r}: no such run in {config['deep']['table']} or "
                             f"{config['deep'].get('variants') or 'a variants table'}; "
                             f"allowed: {', '.join(ids + names)}")
    runs, field = chosen_sensitivity(config, preset)
    for i, run in enumerate(runs):
        if run not in names:
            raise ValueError(f"{field}.{i} = {run!r}: not a variant of "
                             f"deep.variants = {config['deep'].get('variants')!r}; "
                             f"allowed: {', '.join(names) or 'none'}")


def study_scenes(config, preset, table, variants=()):
    """Every job's resolved scene, {(kind, ramp id, P or run): scene}: the gate run once over
    the whole study, so a bad value stops the workflow before any job."""
    rows = deep_rows(table, variants)
    scenes = {}
    for ramp in thin_ramp_ids(config, preset):
        P, seed = parse_ramp(ramp)
        for kind in ("thin_prep", "thin_ramp"):
            scenes[kind, ramp] = thin_scene(config, preset, P, kind, seed=seed)
    relax_P = float(config["thin"]["relax_pressure"])
    scenes["relax", relax_P] = thin_scene(config, preset, relax_P, "relax")
    for run in dict.fromkeys(preset_runs(config, preset) + sensitivity_runs(config, preset, rows)):
        for kind in ("deep_prep", "deep"):
            scenes[kind, run] = deep_scene(config, preset, rows[run], kind)
    return scenes


def material_of(mat_config):
    """The engine's Material for a config entry (``polydispersity`` is geometry, not material)."""
    from grainflow.dem.material import material_from_config

    return material_from_config({k: v for k, v in mat_config.items() if k != "polydispersity"})


def restitution_of(mat_config):
    """Restitution coefficient of the mean pair (m_e = 1/2) of a material config entry."""
    return material_of(mat_config).restitution()


def to_json(obj):
    """Canonical JSON (sorted keys) of a resolved scene or parameter set."""
    return json.dumps(obj, sort_keys=True, separators=(",", ":"))


def _short(value, width=60):
    text = repr(value)
    return text if len(text) <= width else text[:width - 3] + "..."


def schema_message(err):
    """One line for a jsonschema error: the field, the value and what is allowed."""
    path = [str(p) for p in err.absolute_path]
    field = ".".join(path)
    v, limit, schema = err.validator, err.validator_value, err.schema
    if v == "additionalProperties":
        known = sorted(schema.get("properties", {})) or sorted(schema.get("patternProperties", {}))
        extra = sorted(set(err.instance) - set(schema.get("properties", {})))
        extra = [k for k in extra if not any(re.search(p, str(k)) for p in
                                             schema.get("patternProperties", {}))]
        name = ".".join(path + [str(extra[0])]) if extra else field
        return f"unknown key {name}: allowed {', '.join(map(str, known))}"
    if v == "required":
        missing = [k for k in limit if k not in err.instance]
        return f"{'.'.join(path + [str(missing[0])])} is missing"
    if v == "oneOf" and all(set(b) <= {"required", "not"} for b in limit):
        keys = [k for b in limit for k in b["required"]]
        given = [k for k in keys if k in err.instance]
        return (f"{field + ': ' if field else ''}give exactly one of {', '.join(keys)} "
                f"(given: {', '.join(given) or 'none'})")
    allowed = {
        "type": lambda: f"must be {' or '.join(limit) if isinstance(limit, list) else limit}",
        "minimum": lambda: f"allowed >= {limit}", "exclusiveMinimum": lambda: f"allowed > {limit}",
        "maximum": lambda: f"allowed <= {limit}", "exclusiveMaximum": lambda: f"allowed < {limit}",
        "enum": lambda: f"allowed one of {', '.join(map(str, limit))}",
        "pattern": lambda: f"allowed text matching {limit}",
        "multipleOf": lambda: f"allowed a multiple of {limit}",
        "minItems": lambda: f"allowed at least {limit} item(s)",
        "uniqueItems": lambda: "allowed: no value twice",
    }.get(v, lambda: schema.get("description") or err.message)()
    return f"{field or '(top level)'} = {_short(err.instance)}: {allowed}"


def _nan_field(data, path=()):
    """The path (a tuple of keys) of the first NaN in nested dicts and lists, or None.
    (A schema's ranges let NaN through: every comparison with it is false.)"""
    if isinstance(data, float) and math.isnan(data):
        return path
    items = data.items() if isinstance(data, dict) else enumerate(data) if isinstance(data, list) else ()
    for key, value in items:
        found = _nan_field(value, path + (key,))
        if found is not None:
            return found
    return None


def _schema_errors(data, schema_name, root, where):
    """ValueError, one line, naming the field of the first schema violation of ``data``
    (or of its first NaN)."""
    import jsonschema

    nan = _nan_field(data)
    if nan is not None:
        raise ValueError(f"{where}: {'.'.join(map(str, nan))} = nan: allowed a number, not NaN")
    with open(Path(root) / SCHEMA_DIR / schema_name) as fh:
        schema = yaml.safe_load(fh)
    validator = jsonschema.Draft202012Validator(schema)
    errors = sorted(validator.iter_errors(data), key=lambda e: [str(p) for p in e.absolute_path])
    if errors:
        raise ValueError(f"{where}: {schema_message(errors[0])}")


def validate_study(config, preset, table, root=".", variants=None):
    """Every check the workflow makes before any job: the files' schemas (their
    shape), the variants table (:func:`load_variants` when ``variants`` is None),
    the checks spanning files, then every scene through the gate and the
    reductions' parameters.  Returns the resolved scenes (:func:`study_scenes`).

    Raises ValueError, one line, naming the file, the field, the value and what
    is allowed.
    """
    from grainflow.reduce.params import parse_params

    _schema_errors(config, "config.schema.yaml", root, "config/config.yaml")
    _schema_errors(preset, "fidelity.schema.yaml", root, f"preset {config.get('fidelity')}")
    where = config["deep"]["table"]
    for i, row in enumerate(table):
        clean = {k: v for k, v in row.items() if v is not None}
        name = f"run {row['run']}" if row.get("run") else f"line {i + 2}"
        _schema_errors(clean, "table1.schema.yaml", root, f"{where} {name}")
    if variants is None:
        variants = load_variants(config, table, root)
    check_study(config, preset, table, variants)
    try:
        parse_params(preset["reduce"])
    except ValueError as err:
        raise ValueError(f"preset {preset['name']} reduce: {err}") from None
    return study_scenes(config, preset, table, variants)


def load_study(config, root="."):
    """The preset, the Table 1 rows and the variants of ``config``, after
    :func:`validate_study`: what the workflow reads at its start (``common.smk``)."""
    _schema_errors(config, "config.schema.yaml", root, "config/config.yaml")
    preset = load_preset(config["fidelity"], root)
    table = read_table1(Path(root) / config["deep"]["table"])
    variants = load_variants(config, table, root)
    validate_study(config, preset, table, root, variants)
    return preset, table, variants
