"""The paper's simulation protocols as resumable, deterministic state machines.

Each protocol turns a validated scene (:func:`grainflow.scenes.config.validate_scene`)
into engine calls.  Its position (which stage, which step, accumulated block
statistics) is a small JSON-able dict, so :class:`grainflow.scenes.runner.Runner`
can checkpoint it next to the engine state and resume exactly.  All times are
converted to whole numbers of steps once, so a resumed run takes the same steps.

Plates (docs/physics.md section 5): body 1 is the bottom plate, body 2 the top plate.
Sign conventions: the top plate's shear stress reading is
sigma_yx = plate_fx_mean[top] / Lx (negative when the top plate is dragged in +x)
and sigma_yy = plate_fy[top] / Lx (compression positive).
"""

import json
import math
import os
import time

import numpy as np

from grainflow import __version__
from grainflow._numba import engine_flags
from grainflow.io.provenance import CODE_OF, code_hash, git_commit, versions
from grainflow.io.trajectory import TrajectoryWriter
from grainflow.reduce.steady import interface_heights, steady_test
from grainflow.scenes import prepare
from grainflow.scenes.config import steps
from grainflow.scenes.runner import log

BOTTOM, TOP = 1, 2
#: the code that makes a trajectory (recorded as ``code_hash``): the simulate stage's
CODE = CODE_OF["simulate"]
#: the groups the scenes' consumers (grainflow.reduce) need; no ``spin``: nothing
#: in docs/physics.md reads the rotation, so it is left out to keep files small
TRAJECTORY_FIELDS = ("velocities", "plates", "contacts")


def _engine():
    import grainflow.dem as dem
    return dem


def make_material(scene):
    """The engine Material of a scene's ``material`` block."""
    return _engine().material_from_config(scene["material"])


def make_settings(scene, threads, gravity):
    """EngineSettings from a scene's ``engine`` block, the thread count and gravity."""
    e = scene["engine"]
    return _engine().EngineSettings(dt=e["dt"], integrator=e["integrator"], skin=e["skin"],
                                    threads=int(threads), gravity=float(gravity),
                                    max_overlap=e["max_overlap"], solid_age=e["solid_age"])


def plate_stress(sample, Lx):
    """(sigma_yx, sigma_yy) read from the force of the grains on the top plate."""
    return float(sample.plate_fx_mean[1]) / Lx, float(sample.plate_fy_mean[1]) / Lx


class Protocol:
    """Base class: builds the simulation, advances it unit by unit, writes output.

    Subclasses set ``labels`` (per-frame trajectory labels) and implement
    :meth:`build`, :meth:`advance`, :meth:`total_steps`, :meth:`steps_done`.
    ``self.pos`` is the JSON-able position restored on resume.
    """

    labels = ()
    writes_trajectory = True

    def __init__(self, scene, out, threads=1, prep=None):
        self.scene = scene
        self.out = out
        self.threads = int(threads)
        self.prep = prep
        g = scene["geometry"]
        self.Lx = float(g["Lx"])
        self.dt = scene["engine"]["dt"]
        self.material = make_material(scene)
        self.sim = None
        self.writer = None
        self.pos = {}
        self.last_rate = float("nan")
        self.t_c = self.material.collision_time()

    # ------------------------------------------------------------ lifecycle
    def start(self):
        """Fresh start: build the simulation and (if any) a new trajectory writer."""
        self.sim = self.build()
        self.pos = self.initial_position()
        self._open_writer(None)

    def resume(self, slot, frames, position):
        """Restore the engine from checkpoint ``slot`` and the protocol position."""
        self.sim = _engine().Simulation.from_checkpoint(slot, threads=self.threads)
        self.pos = position
        self._open_writer(frames)

    def position(self):
        return self.pos

    def describe(self):
        g = self.scene["geometry"]
        return (f"{self.scene['kind']}: {g['n_grains']} grains, Lx = {g['Lx']}, "
                f"integrator {self.scene['engine']['integrator']}, dt = {self.dt}, "
                f"threads {self.threads}, t_c = {self.t_c:.4g}; scene {self.scene}")

    def finish(self, out):
        if self.writer is not None:
            self.writer.set_attrs(**self.final_attrs())
            self.writer.close()

    def final_attrs(self):
        return {}

    # ------------------------------------------------------------ helpers
    def _open_writer(self, resume_frames):
        if not self.writes_trajectory:
            return
        attrs = {
            "title": f"grainflow {self.scene['kind']} {self.scene['geometry'].get('run', '')}".strip(),
            "programVersion": __version__,
            "scene": self.scene, "material": self.material_record(),
            "engine": {**self.scene["engine"], **engine_flags(), "threads": self.threads},
            "seed": self.scene["seed"], "code_hash": code_hash(CODE), "versions": versions(),
            "git_commit": git_commit() or "", "t_c": self.t_c, "kind": self.scene["kind"],
            "Lx": self.Lx, "prep": "" if self.prep is None else str(self.prep),
        }
        attrs.update(self.extra_attrs())
        self.writer = TrajectoryWriter(self.out, self.sim.state, attrs, fields=TRAJECTORY_FIELDS,
                                       labels=self.labels, format=self.scene["protocol"]["format"],
                                       resume_frames=resume_frames)

    def material_record(self):
        m = self.material
        record = m.to_dict() if hasattr(m, "to_dict") else dict(self.scene["material"])
        record["e_mean_pair"] = float(m.restitution())
        record["t_c_mean_pair"] = float(self.t_c)
        return record

    def extra_attrs(self):
        return {}

    def run_steps(self, n):
        """Advance n steps, timing them for the steps-per-second log."""
        if n > 0:
            wall = time.perf_counter()
            self.sim.run(int(n))
            self.last_rate = n / max(time.perf_counter() - wall, 1e-9)

    def from_prep(self, gravity):
        """The simulation of a preparation checkpoint, with this scene's
        material and engine settings (rebuilt from the state if they differ)."""
        if self.prep is None:
            raise ValueError(f"scene kind {self.scene['kind']!r} needs --prep (a preparation checkpoint)")
        sim = _engine().Simulation.from_checkpoint(self.prep, threads=self.threads)
        g = self.scene["geometry"]
        free = int(np.sum(sim.state.body == 0))
        if free != g["n_grains"] or abs(sim.state.Lx - self.Lx) > 1e-9:
            raise ValueError(f"preparation {self.prep} has {free} free grains and Lx = {sim.state.Lx}; "
                             f"the scene asks for n_grains = {g['n_grains']}, Lx = {self.Lx}")
        settings = make_settings(self.scene, self.threads, gravity)
        if not _same_setup(sim, self.material, settings):
            log(f"note: the scene's material/engine settings differ from those of {self.prep}; "
                "continuing from its state with the scene's (contact history reset)")
            dem = _engine()
            hold = {b: dem.PlateControl("fixed", y_mode="fixed") for b in (BOTTOM, TOP)
                    if np.any(sim.state.body == b)}  # the protocol sets the real controls next
            sim = dem.Simulation(sim.state, self.material, settings, plates=hold)
        return sim

    def log_sample(self, sample, what):
        syx, syy = plate_stress(sample, self.Lx)
        log(f"t = {sample.time:10.4f}  {what}  steps/s = {self.last_rate:9.0f}  "
            f"sigma_yx(top) = {syx:9.3f}  sigma_yy(top) = {syy:9.3f}  "
            f"v_top - v_bottom = {sample.plate_vx[1] - sample.plate_vx[0]:8.4f}")


def _same_setup(sim, material, settings):
    """True when ``sim`` already runs with ``material`` and ``settings`` (threads aside)."""
    a, b = sim.settings.to_dict(), settings.to_dict()
    a.pop("threads")
    b.pop("threads")
    return a == b and sim.material.to_dict() == material.to_dict()


# ============================================================================ preparation

class Preparation(Protocol):
    """Compaction to a dense random packing at rest, output an engine checkpoint.

    thin_prep: loose random layer (:func:`prepare.loose_layer`) between the
    plates, no gravity; bottom plate fixed in y, top plate loaded with P Lx;
    both plates free in x, so that no shear stress is frozen into the packing.
    deep_prep: the same loose layer under gravity 1, bottom plate fixed; the
    top plate (free in x) is loaded with P_e Lx (the engine's plates feel no
    gravity, so the pressure on the bed's surface is P_e).  With
    ``settle_fraction`` > 0 the plate is first held in place for
    ``settle_fraction * time`` while gravity settles the grains, then put on
    the bed and loaded (a gentler start for fragile settings).  A deep scene's
    ``top_plate_mass`` (default: the sum of the plate's grains) is the plate
    body's mass; the load stays the external force P_e Lx whatever the mass,
    since plates feel no gravity (m = P_e Lx / g is the reading in which the
    load is the plate's own weight).

    The preparation stops when it is settled (:func:`settle_state`), checked
    once per time unit after ``settle_min_time``, at two checks in a row: the
    kinetic energy per free grain below ``settle_ke`` P d^2, the top plate's
    speed below ``settle_plate_speed`` and the bulk packing fraction changed by
    less than ``settle_nu_change`` since the previous check.  ``time`` is the
    cap: a preparation that has not settled by then says so in its checkpoint
    notes (``settled`` false) and in the log.
    """

    writes_trajectory = False

    def __init__(self, scene, out, threads=1, prep=None):
        super().__init__(scene, out, threads, prep)
        self.deep = scene["kind"] == "deep_prep"
        p = scene["protocol"]
        self.n_total = steps(p["time"], self.dt)
        self.n_settle = steps(p["time"] * p["settle_fraction"], self.dt) if self.deep else 0
        self.n_min = steps(p["settle_min_time"], self.dt)
        # one check (and log line) per unit time, at least one per checkpoint interval
        self.chunk = max(1, min(steps(1.0, self.dt), steps(p["checkpoint_interval"], self.dt)))
        self.gravity = 1.0 if self.deep else 0.0
        self.pressure = scene["geometry"]["P_e" if self.deep else "P"]

    def initial_position(self):
        return {"done": 0, "stage": "settle" if self.n_settle > 0 else "compact", "nu": None,
                "calm": 0, "settled_time": None, "last": None}

    def _plates(self, top_y_mode):
        dem = _engine()
        mass = self.scene["geometry"].get("top_plate_mass") if self.deep else None
        top = (dem.PlateControl("free", y_mode="fixed", mass=mass) if top_y_mode == "fixed" else
               dem.PlateControl("free", y_mode="load", y_value=self.pressure * self.Lx, mass=mass))
        bottom = dem.PlateControl("fixed" if self.deep else "free", y_mode="fixed")
        return {BOTTOM: bottom, TOP: top}

    def build(self):
        g, p = self.scene["geometry"], self.scene["protocol"]
        rng = np.random.default_rng(self.scene["seed"])
        state = prepare.loose_layer(g["n_grains"], self.Lx, g["polydispersity"], p["place_fraction"], rng,
                                    min_height=g["Ly"])
        settings = make_settings(self.scene, self.threads, self.gravity)
        return _engine().Simulation(state, self.material, settings,
                                    plates=self._plates("fixed" if self.n_settle > 0 else "load"))

    def total_steps(self):
        return self.n_total

    def steps_done(self):
        return self.pos["done"]

    def advance(self):
        pos, p = self.pos, self.scene["protocol"]
        if pos["stage"] == "settle" and pos["done"] >= self.n_settle:
            self.sim = self._lower_top_plate()
            pos["stage"] = "compact"
            log(f"t = {self.sim.time:.4f}: top plate put on the settled bed and loaded with "
                f"P_e Lx = {self.pressure * self.Lx:g}")
        limit = self.n_settle if pos["stage"] == "settle" else self.n_total
        n = min(self.chunk, limit - pos["done"])
        self.run_steps(n)
        pos["done"] += n
        s = self.sim.sample(contacts=False)
        st = self.sim.state
        now = settle_state(s, st, self.pressure, _safe_packing(s, st))
        calm = (pos["stage"] == "compact" and pos["done"] >= self.n_min and pos["nu"] is not None
                and now["ke_per_grain"] < p["settle_ke"] and now["plate_speed"] < p["settle_plate_speed"]
                and abs(now["nu"] - pos["nu"]) < p["settle_nu_change"])
        pos["calm"] = pos["calm"] + 1 if calm else 0
        pos["nu"], pos["last"] = now["nu"], now
        self.log_sample(s, f"{pos['stage']:8s} nu(bulk) = {now['nu']:.4f}  "
                           f"KE/grain/(P d^2) = {now['ke_per_grain']:.2e}  |v_top| = {now['plate_speed']:.2e}")
        if pos["calm"] >= 2:
            pos["settled_time"] = self.sim.time
            log(f"settled at t = {self.sim.time:.4f}: KE per grain {now['ke_per_grain']:.2e} P d^2 "
                f"< {p['settle_ke']:g}, |v_top| {now['plate_speed']:.2e} < {p['settle_plate_speed']:g}, "
                f"nu changed < {p['settle_nu_change']:g} per unit time")
            return True
        return pos["done"] >= self.n_total

    def _lower_top_plate(self):
        state = prepare.with_top_plate_lowered(self.sim.state)
        return _engine().Simulation(state, self.material, make_settings(self.scene, self.threads, self.gravity),
                                    plates=self._plates("load"))

    def notes(self):
        """What the checkpoint records of the preparation: settled or not, when, the criterion."""
        p, pos = self.scene["protocol"], self.pos
        last = pos["last"] or {}
        return {"settled": pos["settled_time"] is not None, "settled_time": pos["settled_time"],
                "prep_time": self.sim.time,
                "criterion": {k: p[k] for k in ("settle_ke", "settle_plate_speed", "settle_nu_change",
                                                "settle_min_time")},
                "final": last}

    def finish(self, out):
        st = self.sim.state
        nu = prepare.packing_fraction(st.y, st.radius, st.body, st.Lx)
        psi_g, psi_l = prepare.bond_order(st.x, st.y, st.radius, st.body, st.Lx)
        notes = self.notes()
        self.sim.checkpoint(out, notes=notes)
        if not notes["settled"]:
            log(f"warning: the preparation did not settle within its cap time = {self.scene['protocol']['time']:g} "
                f"(last: {notes['final']}); its checkpoint says settled = false")
        log(f"prepared: packing fraction (bulk) = {nu:.4f}, bond order |<psi6>| = {psi_g:.3f}, "
            f"<|psi6|> = {psi_l:.3f}, layer top at y = {st.y[st.body == TOP].mean():.3f}")


def settle_state(sample, state, pressure, nu):
    """Kinetic energy per free grain over P d^2 (translation and rotation), the
    top plate's speed [sqrt(g d) or the scene's velocity unit] and the bulk
    packing fraction ``nu``, as a dict of floats."""
    free = state.body == 0
    ke = 0.5 * state.mass[free] * (np.asarray(sample.vx)[free] ** 2 + np.asarray(sample.vy)[free] ** 2)
    ke += 0.5 * state.inertia[free] * np.asarray(sample.omega)[free] ** 2
    speed = float(np.hypot(sample.plate_vx[1], sample.plate_vy[1]))
    return {"ke_per_grain": float(ke.mean() / pressure), "plate_speed": speed if np.isfinite(speed) else 0.0,
            "nu": float(nu)}


def prep_notes(path):
    """The notes a preparation wrote into its checkpoint (dict; empty for older files)."""
    with np.load(path, allow_pickle=False) as data:
        meta = json.loads(str(data["meta"]))
    return meta.get("notes") or {}


def _safe_packing(sample, state):
    try:
        return prepare.packing_fraction(np.asarray(sample.y), state.radius, state.body, state.Lx)
    except ValueError:
        return float("nan")


# ============================================================================ thin ramp

def ramp_deltas(p):
    """The ramp's (delta, direction) list: up from delta_start by delta_step to
    delta_max, then down by delta_step while delta >= delta_min."""
    eps = 1e-9 * max(1.0, p["delta_max"])
    up = [p["delta_start"] + k * p["delta_step"]
          for k in range(int(math.floor((p["delta_max"] - p["delta_start"]) / p["delta_step"] + 1e-9)) + 1)]
    top = up[-1]
    down = [top - k * p["delta_step"] for k in range(1, int(math.floor((top - p["delta_min"]) / p["delta_step"]
                                                                       + 1e-9)) + 1)]
    out = [(round(d, 12), 1) for d in up] + [(round(d, 12), -1) for d in down if d >= p["delta_min"] - eps]
    return out


class ThinRamp(Protocol):
    """Thin Couette ramp (Sec. V): delta = F / (P Lx) up through yield, then down.

    Bottom plate: fixed in y, free in x, pulled by -F; top plate: free in x and
    y, loaded with P Lx, pulled by +F.  Each ramp step settles for settle_time,
    then records a frame every sample_interval for sample_time.
    """

    labels = ("applied_fx", "applied_fy", "ramp_step", "ramp_direction", "applied_delta")

    def __init__(self, scene, out, threads=1, prep=None):
        super().__init__(scene, out, threads, prep)
        p = scene["protocol"]
        self.P = scene["geometry"]["P"]
        self.deltas = ramp_deltas(p)
        self.n_settle = steps(p["settle_time"], self.dt)
        self.n_interval = steps(p["sample_interval"], self.dt)
        self.n_samples = max(1, steps(p["sample_time"], self.dt) // self.n_interval)
        self._controls_for = None

    def extra_attrs(self):
        return {"P": self.P, "ramp_deltas": [d for d, _ in self.deltas],
                "ramp_directions": [k for _, k in self.deltas]}

    def build(self):
        sim = self.from_prep(gravity=0.0)
        return sim

    def initial_position(self):
        return {"k": 0, "sample": -1}

    def total_steps(self):
        return len(self.deltas) * (self.n_settle + self.n_samples * self.n_interval)

    def steps_done(self):
        k, s = self.pos["k"], self.pos["sample"]
        per = self.n_settle + self.n_samples * self.n_interval
        return k * per + (0 if s < 0 else self.n_settle + s * self.n_interval)

    def stage(self):
        """Where the ramp stands, for the progress line: ramp step k of K."""
        k = min(self.pos["k"], len(self.deltas) - 1)
        delta, direction = self.deltas[k]
        return f"ramp step {k + 1} of {len(self.deltas)} ({'up' if direction > 0 else 'down'}, delta = {delta:.4f})"

    def force(self, k):
        return self.deltas[k][0] * self.P * self.Lx

    def apply_controls(self, k):
        dem = _engine()
        F = self.force(k)
        self.sim.set_plate(BOTTOM, dem.PlateControl("force", -F, y_mode="fixed"))
        self.sim.set_plate(TOP, dem.PlateControl("force", F, y_mode="load", y_value=self.P * self.Lx))

    def advance(self):
        k = self.pos["k"]
        if self._controls_for != k:  # a new ramp step, or the first unit after a (re)start
            self.apply_controls(k)
            self._controls_for = k
        if self.pos["sample"] < 0:
            self.run_steps(self.n_settle)
            self.pos["sample"] = 0
            return False
        self.run_steps(self.n_interval)
        s = self.sim.sample(contacts=True)
        delta, direction = self.deltas[k]
        F = self.force(k)
        self.writer.append(s, {"applied_fx": [-F, F], "applied_fy": [0.0, -self.P * self.Lx],
                               "ramp_step": k, "ramp_direction": direction, "applied_delta": delta})
        if self.pos["sample"] + 1 == self.n_samples:  # one log line per ramp step, at its end
            self.log_sample(s, f"ramp step {k + 1}/{len(self.deltas)} ({'up' if direction > 0 else 'down'}) "
                               f"delta = {delta:.4f} done ({self.n_samples} samples)")
        self.pos["sample"] += 1
        if self.pos["sample"] >= self.n_samples:
            self.pos["k"] += 1
            self.pos["sample"] = -1
        return self.pos["k"] >= len(self.deltas)


# ============================================================================ relaxation

class Relaxation(Protocol):
    """Relaxation of a jammed layer after random kicks (Sec. V.B).

    From the preparation at pressure P, delta is raised to sigma_target / P in
    approach_steps equal steps of approach_time each (controls as in the ramp).
    That jammed state is kept (``out + ".jammed.npz"``); for each kick
    amplitude (branch b) the run restarts from it, records pre_kick_time of
    frames, kicks a random kick_fraction of the free grains with velocity
    amplitude A_b (seed derived from the scene seed and b), and records
    record_time of frames every sample_interval.
    """

    labels = ("applied_fx", "applied_fy", "branch", "time_since_kick")

    def __init__(self, scene, out, threads=1, prep=None):
        super().__init__(scene, out, threads, prep)
        p = scene["protocol"]
        self.P = scene["geometry"]["P"]
        self.delta = p["sigma_target"] / self.P
        self.amplitudes = p["kick_amplitudes"]
        self.n_approach = steps(p["approach_time"], self.dt)
        self.n_interval = steps(p["sample_interval"], self.dt)
        self.n_pre = steps(p["pre_kick_time"], self.dt) // self.n_interval
        self.n_rec = steps(p["record_time"], self.dt) // self.n_interval
        self.jammed = out + ".jammed.npz"
        self._controls_for = None

    def extra_attrs(self):
        p = self.scene["protocol"]
        return {"P": self.P, "delta_target": self.delta, "sigma_target": p["sigma_target"],
                "kick_amplitudes": self.amplitudes, "kick_fraction": p["kick_fraction"],
                "kick_seeds": [self.kick_seed(b) for b in range(len(self.amplitudes))]}

    def kick_seed(self, b):
        return int(np.random.SeedSequence([self.scene["seed"], 7919, b]).generate_state(1)[0])

    def build(self):
        if os.path.exists(self.jammed):
            os.remove(self.jammed)
        return self.from_prep(gravity=0.0)

    def initial_position(self):
        return {"stage": "approach", "k": 0, "branch": 0, "sample": 0}

    def per_branch(self):
        return (self.n_pre + self.n_rec) * self.n_interval

    def total_steps(self):
        return len(self.amplitudes) * self.per_branch() + self.scene["protocol"]["approach_steps"] * self.n_approach

    def steps_done(self):
        n_app = self.scene["protocol"]["approach_steps"]
        if self.pos["stage"] == "approach":
            return self.pos["k"] * self.n_approach
        return n_app * self.n_approach + self.pos["branch"] * self.per_branch() + self.pos["sample"] * self.n_interval

    def controls(self, delta):
        dem = _engine()
        F = delta * self.P * self.Lx
        self.sim.set_plate(BOTTOM, dem.PlateControl("force", -F, y_mode="fixed"))
        self.sim.set_plate(TOP, dem.PlateControl("force", F, y_mode="load", y_value=self.P * self.Lx))
        return F

    def advance(self):
        p = self.scene["protocol"]
        pos = self.pos
        if pos["stage"] == "approach":
            k = pos["k"] + 1
            delta_k = self.delta * k / p["approach_steps"]
            self.controls(delta_k)
            self.run_steps(self.n_approach)
            pos["k"] = k
            s = self.sim.sample(contacts=False)
            self.log_sample(s, f"approach {k}/{p['approach_steps']} delta = {delta_k:.4f}")
            if k == p["approach_steps"]:
                self.sim.checkpoint(self.jammed)
                pos.update(stage="branch", branch=0, sample=0)
                v = abs(float(s.plate_vx[1] - s.plate_vx[0]))
                log(f"jammed state at t = {self.sim.time:.4f}: relative plate velocity {v:.3g} "
                    f"({'jammed' if v < 0.05 else 'NOT jammed: the layer already flows at this stress'})")
                self.start_branch()
            return False
        if self._controls_for != pos["branch"]:  # first unit of a branch, or after a resume
            self.controls(self.delta)
            self._controls_for = pos["branch"]
        F = self.delta * self.P * self.Lx
        n_done = pos["sample"]
        if n_done > 0:
            self.run_steps(self.n_interval)
        if n_done == self.n_pre:
            b = pos["branch"]
            self.sim.kick(p["kick_fraction"], self.amplitudes[b], self.kick_seed(b))
            log(f"branch {b}: kicked {p['kick_fraction']:.3g} of the grains with amplitude "
                f"{self.amplitudes[b]} at t = {self.sim.time:.4f}")
        s = self.sim.sample(contacts=True)
        t_since = (n_done - self.n_pre) * self.n_interval * self.dt
        self.writer.append(s, {"applied_fx": [-F, F], "applied_fy": [0.0, -self.P * self.Lx],
                               "branch": pos["branch"], "time_since_kick": t_since})
        self.log_sample(s, f"branch {pos['branch']} t - t_kick = {t_since:8.3f}")
        pos["sample"] += 1
        if pos["sample"] > self.n_pre + self.n_rec:
            pos["branch"] += 1
            if pos["branch"] >= len(self.amplitudes):
                return True
            self.start_branch()
        return False

    def start_branch(self):
        self.sim = _engine().Simulation.from_checkpoint(self.jammed, threads=self.threads)
        self._controls_for = None
        self.pos.update(sample=0)

    def finish(self, out):
        super().finish(out)
        if os.path.exists(self.jammed):
            os.remove(self.jammed)


# ============================================================================ deep layer

def bed_profile(sample, body, bottom, bin_height, nbins):
    """Per-bin coordination counts of one sample, binned by grain centre.

    Bins of ``bin_height`` start at ``bottom`` (the bottom plate's surface).
    Every contact end on a free grain (body 0) counts in that grain's bin:
    Z (all contacts) and Z_s (solid contacts).  Returns (y centres above
    ``bottom``, Z, Z_s), arrays of ``nbins``.
    """
    y = np.asarray(sample.y)
    k = np.clip(((y - bottom) / bin_height).astype(np.int64), 0, nbins - 1)
    ends = np.concatenate([sample.ci, sample.cj])
    solid = np.concatenate([sample.solid, sample.solid]).astype(float)
    free_end = body[ends] == 0
    kb = k[ends[free_end]]
    Z = np.bincount(kb, minlength=nbins).astype(float)
    Zs = np.bincount(kb, weights=solid[free_end], minlength=nbins)
    return (np.arange(nbins) + 0.5) * bin_height, Z, Zs


def deep_observables(sample, body, Lx, bin_height, drive):
    """The scalars the steady-state test follows, from one sample with contacts.

    sigma_yx_plate: the top plate's shear stress, its x force from the grains
    averaged over the interval since the previous sample, / Lx [m g/d];
    plate_height: top plate above the bottom plate [d]; bed_velocity: mean x
    velocity of the free grains [sqrt(g d)]; fluid_thickness: integral of
    (1 - rho) over the bins with contacts [d], rho = Z_s/Z per bin of this
    sample; interface_height: where that rho profile last falls below 0.5
    coming down from the top, above the bottom plate [d]; momentum_uptake:
    the x momentum the bed takes up per time and length of plate,
    -(F_top + F_bottom) / Lx from both plates' x forces from the grains averaged
    over the interval [m g/d], zero in force balance; for a force-driven run also
    plate_vx, the top plate's x velocity [sqrt(g d)].
    """
    bottom, top = float(sample.plate_y[0]), float(sample.plate_y[1])
    nbins = max(1, int(math.ceil((top - bottom) / bin_height)))
    yb, Z, Zs = bed_profile(sample, body, bottom, bin_height, nbins)
    with np.errstate(invalid="ignore", divide="ignore"):
        rho = np.where(Z > 0, Zs / np.maximum(Z, 1), np.nan)
    has = Z > 0
    free = body == 0
    out = {"sigma_yx_plate": float(sample.plate_fx_mean[1]) / Lx,
           "plate_height": top - bottom,
           "bed_velocity": float(np.mean(np.asarray(sample.vx)[free])),
           "fluid_thickness": float(np.sum(1.0 - rho[has]) * bin_height),
           "interface_height": interface_heights(yb, rho),
           "momentum_uptake": -float(sample.plate_fx_mean[0] + sample.plate_fx_mean[1]) / Lx}
    if drive == "force":
        out["plate_vx"] = float(sample.plate_vx[1])
    return out


#: resolution of each observable in the steady-state test, (absolute, relative to |mean|): a
#: change of the halves below it does not matter to what the run measures.  Positions of the
#: profile resolve one bin (1 d) and the plate a quarter grain; stresses and velocities 1-2 %.
#: Slow compaction under shear goes on for hundreds of time units (the plate sinks by a fraction
#: of a grain); with no floor the test would call every affordable run unsteady for it.
#: bed_velocity and momentum_uptake have their own floors (:func:`steady_floors`).
STEADY_RESOLUTION = {"sigma_yx_plate": (0.0, 0.01), "plate_height": (0.25, 0.0),
                     "fluid_thickness": (1.0, 0.0), "interface_height": (1.0, 0.0),
                     "plate_vx": (1e-3, 0.01)}


def steady_floors(series, drive_speed, bin_height):
    """Resolution of each observable of the steady-state test (name -> floor, its units).

    series: name -> 1-D array of :func:`deep_observables`; drive_speed: the top
    plate's x speed [sqrt(g d)], V of a velocity-driven run, None for a force-driven
    one (then the mean |plate_vx| of the series); bin_height [d].  The floors of
    :data:`STEADY_RESOLUTION`, and for bed_velocity the speed times one bin over the
    bed height: the mean bed velocity times the bed height over the drive speed is
    the thickness of a layer moving with the plate that carries the same flux,
    int u dy / V [d], and like the other profile positions it is resolved to one
    bin.  (A floor relative to the bed velocity itself would ask a creeping bed,
    whose mean is 2 % of V, for a resolution of 0.04 % of V.)  momentum_uptake, which
    must vanish, is resolved like the plate stress it is part of (1 % of its mean).
    """
    floors = {name: STEADY_RESOLUTION[name][0] + STEADY_RESOLUTION[name][1] * abs(_mean_of_defined(x))
              for name, x in series.items() if name in STEADY_RESOLUTION}
    if "bed_velocity" in series:
        speed = drive_speed if drive_speed is not None else abs(_mean_of_defined(series["plate_vx"]))
        floors["bed_velocity"] = abs(float(speed)) * bin_height / _mean_of_defined(series["plate_height"])
    if "momentum_uptake" in series:
        floors["momentum_uptake"] = STEADY_RESOLUTION["sigma_yx_plate"][1] * abs(
            _mean_of_defined(series["sigma_yx_plate"]))
    return floors


def _mean_of_defined(x):
    """Mean of the values of x that are not NaN; NaN (without NumPy's warning) when none is."""
    x = np.asarray(x, dtype=float)
    return float(np.nanmean(x)) if (~np.isnan(x)).any() else math.nan


#: observables of :func:`deep_observables` that vanish in a steady state (tested by their mean)
VANISHING = ("momentum_uptake",)


class DeepRun(Protocol):
    """Deep layer under gravity (Sec. VI): transient to a steady state, then a window.

    Bottom plate fixed; top plate loaded with P_e Lx (plates feel no gravity) and
    driven in x at velocity V (y free) or by the force F_t.  Every
    ``sample_interval`` the protocol records the observables of
    :func:`deep_observables` (the plate stress averaged over the interval, not
    one instant).  The transient writes one frame (phase 0) per block of
    ``block_time``; at the end of each block, once ``steady_window`` of driving
    has passed, the halves test of :mod:`grainflow.reduce.steady` runs on the
    last ``steady_window`` of every observable (the bed's momentum uptake, which
    must vanish, by its mean: force balance).  The transient ends when it
    holds or after ``max_time``; then frames (phase 1) are written every
    sample_interval for ``window``, and the same test runs on the window's own
    halves.  The file's ``steady`` attribute is 1 only when both passed.
    A force-driven plate faster than ``max_plate_speed`` (when set) at the end of
    a block has run away: the transient stops there, the window shrinks to two
    blocks (frames for the reduction, at a fraction of the cost) and the file
    says ``runaway = 1`` (never steady).
    """

    labels = ("applied_fx", "applied_fy", "phase")

    def __init__(self, scene, out, threads=1, prep=None):
        super().__init__(scene, out, threads, prep)
        p, g = scene["protocol"], scene["geometry"]
        self.n_interval = steps(p["sample_interval"], self.dt)
        self.per_block = max(1, steps(p["block_time"], self.dt) // self.n_interval)
        self.max_blocks = max(1, int(math.ceil(steps(p["max_time"], self.dt) /
                                               (self.per_block * self.n_interval) - 1e-9)))
        self.n_window = max(1, steps(p["window"], self.dt) // self.n_interval)
        self.n_test = max(8, steps(p["steady_window"], self.dt) // self.n_interval)
        self.drive = g["drive"]
        self.F = g.get("F_t", 0.0) if self.drive == "force" else 0.0
        self.max_speed = p["max_plate_speed"] if self.drive == "force" else None
        self.n_runaway_window = min(self.n_window, 2 * self.per_block)

    def extra_attrs(self):
        g = self.scene["geometry"]
        drive = {"V": g["V"]} if self.drive == "velocity" else {"F_t": g["F_t"]}
        notes = prep_notes(self.prep) if self.prep else {}
        return {"run": g["run"], "P_e": g["P_e"], "drive": self.drive, **drive,
                "transient_sampling": "one frame (phase 0) at the end of every block",
                "prep_settled": int(bool(notes.get("settled", False))),
                "prep_notes": json.dumps(notes, sort_keys=True)}

    def build(self):
        sim = self.from_prep(gravity=1.0)
        self.load = self.scene["geometry"]["P_e"] * self.Lx  # plates feel no gravity in the engine
        self.body = sim.state.body  # original order, as in the samples; fixed for the run
        self.apply_controls(sim)
        return sim

    def apply_controls(self, sim):
        dem = _engine()
        g = self.scene["geometry"]
        mass = g["top_plate_mass"]  # None: the sum of its grains
        top = dem.PlateControl("velocity", g["V"], y_mode="load", y_value=self.load, mass=mass) \
            if self.drive == "velocity" else dem.PlateControl("force", self.F, y_mode="load", y_value=self.load,
                                                               mass=mass)
        sim.set_plate(BOTTOM, dem.PlateControl("fixed", y_mode="fixed"))
        sim.set_plate(TOP, top)

    def resume(self, slot, frames, position):
        super().resume(slot, frames, position)
        self.load = position["load"]
        self.body = self.sim.state.body
        self.apply_controls(self.sim)

    def initial_position(self):
        self.sim.plate_reading()  # the first interval starts with the drive
        return {"stage": "transient", "t0": self.sim.time, "block": 0, "sample": 0, "series": {},
                "window_series": {}, "steady_time": None, "steady_reached": 0, "tests": [],
                "window_test": None, "load": self.load, "runaway": 0, "n_window": self.n_window}

    def total_steps(self):
        return (self.max_blocks * self.per_block + self.pos["n_window"]) * self.n_interval

    def steps_done(self):
        pos = self.pos
        if pos["stage"] == "transient":
            return (pos["block"] * self.per_block + pos["sample"]) * self.n_interval
        return (self.max_blocks * self.per_block + pos["sample"]) * self.n_interval

    def labels_now(self, phase):
        return {"applied_fx": [0.0, self.F], "applied_fy": [0.0, -self.load], "phase": phase}

    def stage(self):
        """Where the run stands, for the progress line: the transient's block and its last
        steady-state test, or the production window's sample."""
        pos = self.pos
        if pos["stage"] == "production":
            return f"production window, sample {pos['sample']} of {pos['n_window']}"
        last = pos["tests"][-1] if pos["tests"] else None
        test = ("steady-state test waits for steady_window" if last is None else
                "last test: " + ", ".join(k for k, v in last.items() if isinstance(v, dict) and
                                          v.get("result") != "agree") + " not steady")
        return f"transient block {pos['block']} of at most {self.max_blocks} ({test})"

    def _record(self, key):
        p = self.scene["protocol"]
        s = self.sim.sample(contacts=True)
        obs = deep_observables(s, self.body, self.Lx, p["bin_height"], self.drive)
        series = self.pos[key]
        for name, value in obs.items():
            series.setdefault(name, []).append(value)
        return s


    def _test(self, key, n):
        series = {name: np.asarray(v[-n:]) for name, v in self.pos[key].items()}
        p = self.scene["protocol"]
        speed = self.scene["geometry"]["V"] if self.drive == "velocity" else None
        floors = steady_floors(series, speed, p["bin_height"])
        return steady_test(series, p["steady_tolerance"], floors, vanishing=VANISHING)

    def advance(self):
        pos = self.pos
        self.run_steps(self.n_interval)
        if pos["stage"] == "production":
            s = self._record("window_series")
            self.writer.append(s, self.labels_now(1))
            pos["sample"] += 1
            done = pos["sample"] >= pos["n_window"]
            if pos["sample"] % max(1, self.per_block) == 0 or done:
                self.log_sample(s, f"production {pos['sample']}/{pos['n_window']}")
            if done:
                result = self._test("window_series", pos["n_window"])
                pos["window_test"] = result.to_dict()
                log(f"production window: {result.summary()}")
            return done
        s = self._record("series")
        pos["sample"] += 1
        if pos["sample"] < self.per_block:
            return False
        self.writer.append(s, self.labels_now(0))
        pos["block"] += 1
        pos["sample"] = 0
        n_done = pos["block"] * self.per_block
        if n_done >= self.n_test:
            result = self._test("series", self.n_test)
            pos["tests"].append({"t": self.sim.time, **result.to_dict()})
            ok, what = result.steady, result.summary()
        else:
            ok, what = False, f"waiting for steady_window ({n_done}/{self.n_test} samples)"
        syx = np.mean(pos["series"]["sigma_yx_plate"][-self.per_block:])
        self.log_sample(s, f"block {pos['block']}/{self.max_blocks} <sigma_yx(plate)> = {syx:8.3f}  {what}")
        if self.max_speed is not None:
            speed = abs(float(np.mean(pos["series"]["plate_vx"][-self.per_block:])))
            if speed > self.max_speed:
                ok, pos["runaway"], pos["n_window"] = False, 1, self.n_runaway_window
                log(f"runaway: the plate moves at {speed:.4g} > max_plate_speed = {self.max_speed:g}; "
                    f"the transient stops and the window shrinks to {self.n_runaway_window} samples")
        if ok or pos["block"] >= self.max_blocks or pos["runaway"]:
            pos["stage"] = "production"
            pos["steady_time"] = self.sim.time
            pos["steady_reached"] = int(ok)
            log(f"{'steady state' if ok else 'max_time reached without a steady state'} at "
                f"t = {self.sim.time:.4f} ({pos['block']} blocks); production window of "
                f"{self.scene['protocol']['window']} starts")
        return False

    def final_attrs(self):
        pos = self.pos
        window_ok = bool(pos["window_test"] and pos["window_test"]["steady"])
        return {"steady": int(bool(pos["steady_reached"]) and window_ok and not pos["runaway"]),
                "runaway": pos["runaway"],
                "steady_time": pos["steady_time"], "steady_start": pos["steady_time"],
                "steady_reached": pos["steady_reached"], "window_steady": int(window_ok),
                # sorted keys: a resumed run's position comes back from JSON with sorted keys
                "steady_test": json.dumps({"transient": pos["tests"][-1] if pos["tests"] else None,
                                           "window": pos["window_test"]}, sort_keys=True),
                "drive_start_time": pos["t0"], "transient_blocks": pos["block"],
                "transient_series": json.dumps(pos["series"], sort_keys=True),
                "window_series": json.dumps(pos["window_series"], sort_keys=True),
                "top_plate_load": self.load}


PROTOCOLS = {"thin_prep": Preparation, "deep_prep": Preparation, "thin_ramp": ThinRamp,
             "relax": Relaxation, "deep": DeepRun}
