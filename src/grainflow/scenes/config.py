"""The single gate of every scene: resolution and validation.

A scene is ``{"kind", "seed", "geometry", "material", "engine", "protocol"}``
(docs/interfaces.md, section 6).  Every scene that runs -- the workflow's
(:func:`grainflow.config.thin_scene` / :func:`grainflow.config.deep_scene`)
and the study's (:mod:`grainflow.study.pipeline`) -- is made by
:func:`resolve_scene` and checked by :func:`validate_scene` against the tables
below, the one home of a scene's bounds: unknown keys, wrong types and values
out of range raise :class:`SceneError` (a ValueError) naming the field, the
value and what is allowed; optional protocol keys get their defaults, so the
returned dict is the fully resolved scene that goes into the trajectory's
``scene`` attribute.  The time-step limit is the engine's
(:func:`grainflow.dem.material.check_time_step`), asked here.
"""

import copy
import math
from dataclasses import dataclass

from grainflow.io.jsonarg import parse_json_object

KINDS = ("thin_prep", "thin_ramp", "relax", "deep_prep", "deep")
THIN_KINDS = ("thin_prep", "thin_ramp", "relax")
DEEP_KINDS = ("deep_prep", "deep")
INTEGRATORS = ("verlet", "gear")
DRIVES = ("velocity", "force")
TRAJECTORY_FORMATS = ("netcdf4", "amber")
SECTIONS = ("geometry", "material", "engine", "protocol")
#: diameter of the plate grains (the plates are chains of such grains)
PLATE_DIAMETER = 2.0
_REQUIRED = object()


class SceneError(ValueError):
    """A scene value the engine cannot honour; ``field`` is the section or the
    ``section.key`` at fault (None for the scene as a whole)."""

    def __init__(self, message, field=None):
        super().__init__(message)
        self.field = field


@dataclass(frozen=True)
class Key:
    """One allowed key: type ("int", "float", "bool", "str", "floats"),
    bounds ``lo``/``hi`` (``open_lo``/``open_hi`` exclude them), choices, default."""
    type: str
    lo: float = None
    hi: float = None
    open_lo: bool = False
    open_hi: bool = False
    choices: tuple = None
    default: object = _REQUIRED

    def describe(self):
        if self.choices:
            return f"one of {list(self.choices)}"
        lo = "" if self.lo is None else f"{self.lo} {'<' if self.open_lo else '<='} "
        hi = "" if self.hi is None else f" {'<' if self.open_hi else '<='} {self.hi}"
        what = {"int": "an integer", "float": "a number", "bool": "true or false",
                "str": "a string", "floats": "a non-empty list of numbers"}[self.type]
        return f"{what}" + (f" with {lo}value{hi}" if (lo or hi) else "")


def required_keys(table):
    """The keys of a section table (e.g. :data:`ENGINE`) that have no default, sorted."""
    return sorted(k for k, spec in table.items() if spec.default is _REQUIRED)


def _pos(hi, default=_REQUIRED):
    return Key("float", 0.0, hi, open_lo=True, default=default)


# The one set of bounds of a scene's values: the workflow's schemas check only
# the shape of config.yaml and the presets, and every scene passes these tables.
# A Verlet skin above 2 d buys nothing (the lists hold many times the contacts);
# kt_over_kn above 1 is stiffer tangentially than normally, outside elastic disks.
GEOMETRY_COMMON = {
    "n_grains": Key("int", 1, 1_000_000),
    "Lx": Key("float", 4.0, 10_000.0),
    "Ly": _pos(100_000.0),
    "polydispersity": Key("float", 0.0, 1.0, open_hi=True),
}
GEOMETRY = {
    "thin": {**GEOMETRY_COMMON, "P": _pos(1e6)},
    "deep_prep": {**GEOMETRY_COMMON, "P_e": _pos(1e6), "run": Key("str", default=""),
                  "top_plate_mass": Key("float", 0.0, 1e9, open_lo=True, default=None)},
    "deep": {**GEOMETRY_COMMON, "P_e": _pos(1e6), "run": Key("str", default=""),
             "top_plate_mass": Key("float", 0.0, 1e9, open_lo=True, default=None),
             "drive": Key("str", choices=DRIVES),
             "V": Key("float", -1e4, 1e4, default=None),
             "F_t": Key("float", -1e9, 1e9, default=None)},
}
MATERIAL = {
    "mu": Key("float", 0.0, 100.0),
    "e": Key("float", 0.0, 1.0, open_lo=True, default=None),
    "gamma_n": Key("float", 0.0, 1e6, default=None),
    "k_n": _pos(1e10),
    "kt_over_kn": Key("float", 0.0, 1.0),
    "clamp_fn": Key("bool", default=True),
}
ENGINE = {
    "integrator": Key("str", choices=INTEGRATORS),
    "dt": Key("float", 0.0, 0.01, open_lo=True),
    "skin": _pos(2.0),
    "max_overlap": Key("float", 0.0, 0.5, open_lo=True),
    # t*, the age (in t_c) beyond which a stuck contact counts as solid (grainflow.dem.simulation)
    "solid_age": Key("float", 0.0, 100.0, open_lo=True, default=1.1),
}
_CKPT = Key("float", 0.0, 1e7, open_lo=True, default=50.0)
_FORMAT = Key("str", choices=TRAJECTORY_FORMATS, default="netcdf4")
#: a preparation's settle criterion (grainflow.scenes.protocols.Preparation)
_SETTLE = {"settle_ke": Key("float", 0.0, 1.0, open_lo=True, default=1e-5),
           "settle_plate_speed": Key("float", 0.0, 10.0, open_lo=True, default=5e-2),
           "settle_nu_change": Key("float", 0.0, 1.0, open_lo=True, default=1e-3),
           "settle_min_time": Key("float", 0.0, 1e6, default=5.0)}
PROTOCOL = {
    "thin_prep": {"time": _pos(1e7), "checkpoint_interval": _CKPT,
                  "place_fraction": Key("float", 0.05, 0.5, default=0.45), **_SETTLE},
    "deep_prep": {"time": _pos(1e7), "checkpoint_interval": _CKPT,
                  "place_fraction": Key("float", 0.05, 0.5, default=0.45),
                  "settle_fraction": Key("float", 0.0, 1.0, open_hi=True, default=0.0), **_SETTLE},
    "thin_ramp": {"delta_start": Key("float", 0.0, 100.0), "delta_max": Key("float", 0.0, 100.0),
                  "delta_step": _pos(100.0), "delta_min": Key("float", 0.0, 100.0),
                  "settle_time": Key("float", 0.0, 1e6), "sample_time": _pos(1e6),
                  "sample_interval": _pos(1e6), "checkpoint_interval": _CKPT, "format": _FORMAT},
    "relax": {"sigma_target": _pos(1e6), "approach_steps": Key("int", 1, 100_000),
              "approach_time": _pos(1e6), "kick_fraction": Key("float", 0.0, 1.0, open_lo=True),
              "kick_amplitudes": Key("floats", 0.0, 1e4, open_lo=True),
              "record_time": _pos(1e6), "sample_interval": _pos(1e6),
              "pre_kick_time": Key("float", 0.0, 1e6, default=1.0),
              "checkpoint_interval": _CKPT, "format": _FORMAT},
    "deep": {"block_time": _pos(1e6), "max_time": _pos(1e7), "window": _pos(1e7),
             "sample_interval": _pos(1e6), "steady_tolerance": _pos(1e3),
             "steady_window": _pos(1e7),
             # a force-driven top plate faster than this (|v_x|, sqrt(g d)) has run away: the
             # transient stops, the window shrinks to two blocks, the file says runaway = 1
             "max_plate_speed": Key("float", 0.0, 1e6, open_lo=True, default=None),
             "bin_height": Key("float", 0.1, 100.0, default=1.0),
             "checkpoint_interval": _CKPT, "format": _FORMAT},
}


#: largest expected mean overlap per mean grain diameter, P / k_n, that a scene may ask for
MAX_MEAN_OVERLAP = 0.02


def check_soft_contact_pressure(pressure, k_n, where):
    """Refuse a confining pressure at which the soft disks stop modelling hard grains.

    In a dense 2D packing under pressure P (force per length) the mean contact
    force is about P d (pi d P / (nu Z) with nu ~ 0.82, Z ~ 4), so the mean
    overlap is about P / k_n diameters.  Measured by the extremes study
    (``grainflow study extremes``: unsheared thin layers of 100 grains, L_x = 10,
    and 240 grains, L_x = 24, at k_n = 2e5, e = 0.92, mu = 0.5, dt = 1e-4 and
    1.99e-4; F_n / k_n over the contacts of every recorded frame):

    ======  =======  ============  ============  =========
    P       P / k_n  mean / d      largest / d   nu
    ======  =======  ============  ============  =========
    1       5e-6     0.6-0.8e-5    2-5e-5        0.80-0.82
    10      5e-5     0.6-0.8e-4    2-4e-4        0.80-0.84
    100     5e-4     6.2-7.6e-4    2.1-3.3e-3    0.82
    1000    5e-3     4.7-5.2e-3    1.4-2.7e-2    0.83
    4000    2e-2     1.6e-2        5.5-8.2e-2    0.86
    ======  =======  ============  ============  =========

    The estimate P / k_n holds to 5-60 % (residual motion adds to it at low P),
    and the largest overlap is 3-5 times the mean.  The limit is a mean overlap
    of 2 % of d (P = 4000 at k_n = 2e5): there the largest overlaps reach 5-8 %
    of d, close to the engine's default blow-up threshold 0.1 (R_i + R_j) (a
    60-grain layer loaded at once from P = 40 to P = 3000 passes it, and a
    loose layer compacted directly at P = 10000 passes 0.3), and the packing
    fraction has risen to 0.86, 4-5 % above the hard-disk value nu_c = 0.82 on
    which the kinetic theory (G(nu), docs/physics.md section 7) is built: the layer no
    longer behaves as hard grains.  P = 1 ... 1000 at k_n = 2e5 (mean overlaps
    up to 0.5 % of d) pass with a factor 4 to spare.

    pressure: the confining pressure (force per length); k_n: normal stiffness;
    where: the field to name in the message.  Raises ValueError naming the
    field, the estimated overlap, the allowed range and what to change.
    """
    overlap = float(pressure) / float(k_n)
    if overlap > MAX_MEAN_OVERLAP:
        raise ValueError(
            f"{where} = {pressure:g} with k_n = {k_n:g}: the expected mean overlap P/k_n = "
            f"{overlap:.3g} d exceeds the soft-contact limit {MAX_MEAN_OVERLAP:g} d, beyond which "
            f"the Hookean soft disks stop modelling hard grains; allowed P <= "
            f"{MAX_MEAN_OVERLAP * k_n:g} at this k_n: lower P or raise k_n to at least "
            f"{pressure / MAX_MEAN_OVERLAP:g}")


def bed_weight(geometry):
    """Weight per length of a deep bed's grains (g = 1, m = d^2, diameters uniform in
    [1 - D/2, 1 + D/2]): what the bottom carries beside the plate load P_e."""
    return geometry["n_grains"] * (1.0 + geometry["polydispersity"] ** 2 / 12.0) / geometry["Lx"]


def _check_value(where, key, spec, value):
    field = f"{where}.{key}"
    if spec.type == "bool":
        ok = isinstance(value, bool)
    elif spec.type == "int":
        ok = isinstance(value, int) and not isinstance(value, bool)
    elif spec.type == "float":
        ok = isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
    elif spec.type == "str":
        ok = isinstance(value, str)
    else:  # floats
        ok = (isinstance(value, list) and len(value) > 0 and all(
            isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in value))
    if not ok:
        raise SceneError(f"scene {field} = {value!r}: must be {spec.describe()}", field)
    if spec.choices and value not in spec.choices:
        raise SceneError(f"scene {field} = {value!r} is not known to the engine: "
                         f"allowed {spec.describe()}", field)
    values = value if spec.type == "floats" else [value] if spec.type in ("int", "float") else []
    for v in values:
        if ((spec.lo is not None and (v < spec.lo or (spec.open_lo and v == spec.lo)))
                or (spec.hi is not None and (v > spec.hi or (spec.open_hi and v == spec.hi)))):
            raise SceneError(f"scene {field} = {value!r} out of range: allowed {spec.describe()}",
                             field)
    return float(value) if spec.type == "float" else [float(v) for v in value] \
        if spec.type == "floats" else value


def _check_section(where, table, section):
    if not isinstance(section, dict):
        raise SceneError(f"scene {where} = {section!r}: must be a mapping with keys {sorted(table)}",
                         where)
    unknown = sorted(set(section) - set(table))
    if unknown:
        raise SceneError(f"scene {where} has unknown keys {unknown}: allowed {sorted(table)}",
                         f"{where}.{unknown[0]}")
    out = {}
    for key, spec in table.items():
        if key not in section or section[key] is None:
            if spec.default is _REQUIRED:
                raise SceneError(f"scene {where}.{key} is missing: it must be {spec.describe()}",
                                 f"{where}.{key}")
            out[key] = copy.deepcopy(spec.default)
        else:
            out[key] = _check_value(where, key, spec, section[key])
    return out


def resolve_scene(kind, seed, geometry, material, engine, protocol, overrides=None):
    """The one way a scene is made: its sections, then ``overrides``, validated.

    geometry, engine, protocol: the scene's sections (dicts); material: a material
    entry of the config (``material.thin`` / ``material.deep``), whose
    ``polydispersity`` goes to the geometry; overrides: ``{section: {key: value}}``
    applied last, so a scene states exactly where it departs from its base.
    Returns the validated, fully resolved scene (:func:`validate_scene`).
    """
    material = dict(material)
    geometry = dict(geometry)
    if "polydispersity" in material:
        geometry.setdefault("polydispersity", material.pop("polydispersity"))
    scene = {"kind": kind, "seed": seed, "geometry": geometry, "material": material,
             "engine": dict(engine), "protocol": dict(protocol)}
    for section, changes in (overrides or {}).items():
        if section not in SECTIONS:
            raise SceneError(f"scene overrides: unknown section {section!r}; allowed {list(SECTIONS)}")
        scene[section].update(changes)
    return validate_scene(scene)


def validate_scene(scene):
    """Check a scene dict (or its JSON text) and return it fully resolved.

    Raises SceneError naming the field, the value and the allowed range for any
    unknown key, missing key, wrong type or value out of range, and for
    inconsistent combinations (both or neither of ``e``/``gamma_n``; friction
    switched off by ``kt_over_kn = 0`` under ``mu > 0``; a ``dt`` beyond the
    engine's stability limit; a velocity drive without ``V``; a ramp whose
    ``delta_start`` lies outside ``[delta_min, delta_max]``; an ``Lx`` that is
    not a multiple of the plate grain diameter 2; more grain area than the
    nominal ``Lx * Ly`` box holds at random close packing; a pressure beyond the
    soft-contact limit, :func:`check_soft_contact_pressure`).  A resolved scene
    validates to itself.
    """
    if isinstance(scene, (str, bytes)):
        scene = parse_json_object(scene, "scene")
    if not isinstance(scene, dict):
        raise SceneError(f"scene must be a JSON object, got {type(scene).__name__}")
    top = {"kind", "seed", *SECTIONS}
    unknown = sorted(set(scene) - top)
    if unknown:
        raise SceneError(f"scene has unknown keys {unknown}: allowed {sorted(top)}")
    missing = sorted(top - set(scene))
    if missing:
        raise SceneError(f"scene lacks the keys {missing}")
    kind = scene["kind"]
    if kind not in KINDS:
        raise SceneError(f"scene kind = {kind!r} is not known to the engine: allowed {list(KINDS)}")
    seed = scene["seed"]
    if not isinstance(seed, int) or isinstance(seed, bool) or not 0 <= seed < 2 ** 63:
        raise SceneError(f"scene seed = {seed!r} out of range: allowed an integer 0 <= seed < 2^63")
    gtable = GEOMETRY["thin"] if kind in THIN_KINDS else GEOMETRY[kind]
    out = {"kind": kind, "seed": seed,
           "geometry": _check_section("geometry", gtable, scene["geometry"]),
           "material": _check_section("material", MATERIAL, scene["material"]),
           "engine": _check_section("engine", ENGINE, scene["engine"]),
           "protocol": _check_section("protocol", PROTOCOL[kind], scene["protocol"])}
    _check_combinations(out)
    return out


def pair_masses(polydispersity):
    """Effective masses (lightest, heaviest) of the contact pairs of a layer: free
    grains of diameters in [1 - D/2, 1 + D/2] with m = d^2 (the engine's
    default mass) touching each other or a plate grain of diameter 2."""
    plate = PLATE_DIAMETER ** 2
    m_lo = (1.0 - polydispersity / 2.0) ** 2
    m_hi = (1.0 + polydispersity / 2.0) ** 2
    return (min(m_lo / 2.0, m_lo * plate / (m_lo + plate)),
            max(m_hi / 2.0, m_hi * plate / (m_hi + plate)))


def max_stable_dt(material, polydispersity):
    """The engine's largest dt for a layer of this polydispersity (t_c/10 of its
    lightest pair, :func:`grainflow.dem.material.max_time_step`); material: an
    engine Material."""
    from grainflow.dem.material import max_time_step

    return max_time_step(material, pair_masses(polydispersity)[0])


def _check_material(s):
    """The contact law as the engine takes it, and the engine's time-step limit."""
    from grainflow.dem.material import check_time_step, material_from_config

    m = s["material"]
    if m["kt_over_kn"] == 0 and m["mu"] > 0:
        raise SceneError(f"scene material.kt_over_kn = 0 with mu = {m['mu']}: k_t = 0 leaves no "
                         "tangential force, so friction would be off without saying so; allowed "
                         "0 < kt_over_kn <= 1, or mu = 0 for frictionless grains",
                         "material.kt_over_kn")
    lightest, heaviest = pair_masses(s["geometry"]["polydispersity"])
    try:
        material = material_from_config(m)
        material.check_underdamped(heaviest)
    except ValueError as err:
        raise SceneError(f"scene material: {err}", "material") from None
    try:
        check_time_step(material, s["engine"]["dt"], lightest, heaviest)
    except ValueError as err:
        raise SceneError(f"scene engine.{err}", "engine.dt") from None


def _check_combinations(s):
    g, m, p = s["geometry"], s["material"], s["protocol"]
    if (m["e"] is None) == (m["gamma_n"] is None):
        raise SceneError(f"scene material: give exactly one of e (restitution) and gamma_n "
                         f"(got e = {m['e']}, gamma_n = {m['gamma_n']})", "material")
    for key in ("e", "gamma_n"):
        if m[key] is None:
            del m[key]
    _check_material(s)
    if abs(g["Lx"] / PLATE_DIAMETER - round(g["Lx"] / PLATE_DIAMETER)) > 1e-9:
        raise SceneError(f"scene geometry.Lx = {g['Lx']} must be a multiple of 2 "
                         "(the plates are chains of diameter-2 grains)", "geometry.Lx")
    # mean grain area for diameters uniform in [1 - D/2, 1 + D/2]: pi/4 (1 + D^2/12)
    area = g["n_grains"] * math.pi / 4.0 * (1.0 + g["polydispersity"] ** 2 / 12.0)
    nu = area / (g["Lx"] * g["Ly"])
    if nu > 0.9:
        raise SceneError(f"scene geometry: n_grains = {g['n_grains']} grains fill "
                         f"{nu:.2f} of Lx * Ly = {g['Lx']} * {g['Ly']}: allowed <= 0.9 (denser "
                         "than any packing of disks); raise Ly", "geometry")
    try:
        if s["kind"] in THIN_KINDS:
            check_soft_contact_pressure(g["P"], m["k_n"], "scene geometry.P")
        else:
            weight = bed_weight(g)
            check_soft_contact_pressure(g["P_e"] + weight, m["k_n"],
                                        f"scene geometry.P_e + the bed's weight per length "
                                        f"({g['P_e']:g} + {weight:.4g})")
    except ValueError as err:
        raise SceneError(str(err), "geometry.P" if s["kind"] in THIN_KINDS else "geometry.P_e") \
            from None
    if s["kind"] == "deep":
        need = "V" if g["drive"] == "velocity" else "F_t"
        other = "F_t" if need == "V" else "V"
        if g[need] is None or g[other] is not None:
            raise SceneError(f"scene geometry: drive = {g['drive']!r} needs {need} and no {other} "
                             f"(got V = {g['V']}, F_t = {g['F_t']})", "geometry.drive")
        del g[other]
    dt = s["engine"]["dt"]
    for key, value in p.items():
        if key.endswith(("_time", "_interval")) or key in ("time", "window", "max_time"):
            if 0 < value < dt:
                raise SceneError(f"scene protocol.{key} = {value} is shorter than one time step "
                                 f"dt = {dt}: allowed 0 or >= dt", f"protocol.{key}")
    if s["kind"] == "thin_ramp":
        _check_ramp(p)
    if s["kind"] in ("thin_ramp", "relax", "deep"):
        span = {"thin_ramp": "sample_time", "relax": "record_time", "deep": "window"}[s["kind"]]
        if p["sample_interval"] > p[span]:
            raise SceneError(f"scene protocol.sample_interval = {p['sample_interval']} exceeds "
                             f"{span} = {p[span]}: allowed sample_interval <= {span}",
                             "protocol.sample_interval")
    if s["kind"] == "deep":
        if p["steady_window"] > p["max_time"]:
            raise SceneError(f"scene protocol.steady_window = {p['steady_window']} exceeds max_time = "
                             f"{p['max_time']}: allowed steady_window <= max_time", "protocol.steady_window")
        if p["sample_interval"] > p["block_time"]:
            raise SceneError(f"scene protocol.sample_interval = {p['sample_interval']} exceeds "
                             f"block_time = {p['block_time']}: allowed sample_interval <= block_time",
                             "protocol.sample_interval")
    if s["kind"] == "relax":
        delta = p["sigma_target"] / g["P"]
        if delta >= 10:
            raise SceneError(f"scene protocol.sigma_target = {p['sigma_target']} gives delta = "
                             f"sigma_target / P = {delta:g}: allowed delta < 10",
                             "protocol.sigma_target")


def _check_ramp(p):
    """A ramp starts inside [delta_min, delta_max] and its step fits the way up."""
    if not p["delta_start"] <= p["delta_max"]:
        raise SceneError(f"scene protocol.delta_start = {p['delta_start']} exceeds "
                         f"delta_max = {p['delta_max']}: allowed delta_start <= delta_max",
                         "protocol.delta_start")
    if not p["delta_min"] <= p["delta_start"]:
        raise SceneError(f"scene protocol.delta_min = {p['delta_min']} exceeds "
                         f"delta_start = {p['delta_start']}: allowed delta_min <= delta_start",
                         "protocol.delta_min")
    span = p["delta_max"] - p["delta_start"]
    if span > 0 and p["delta_step"] > span + 1e-9 * max(1.0, p["delta_max"]):
        raise SceneError(f"scene protocol.delta_step = {p['delta_step']} exceeds the ramp range "
                         f"delta_max - delta_start = {span:.6g}: allowed delta_step <= {span:.6g}",
                         "protocol.delta_step")


def steps(time, dt):
    """Number of steps of length ``dt`` in ``time`` (rounded; times are multiples of dt)."""
    return int(round(time / dt))
