"""The paper's simulation protocols as resumable, deterministic state machines.

Each protocol turns a validated scene (:func:`grainflow.scenes.config.validate_scene`)
into engine calls.  Its position (which stage, which step, accumulated block
statistics) is a small JSON-able dict, so :class:`grainflow.scenes.runner.Runner`
can checkpoint it next to the engine state and resume exactly.  All times are
converted to whole numbers of steps once, so a resumed run takes the same steps.

Plates (docs/physics.md section 5): body 1 is the bottom plate, body 2 the top plate.
Sign conventions: the top plate's shear stress reading is
sigma_yx = plate_fx[top] / Lx (negative when the top plate is dragged in +x)
and sigma_yy = plate_fy[top] / Lx (compression positive).
"""

import math
import os
import time

import numpy as np

from grainflow import __version__
from grainflow._numba import engine_flags
from grainflow.io.provenance import CODE_OF, code_hash, git_commit, versions
from grainflow.io.trajectory import TrajectoryWriter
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
                                    max_overlap=e["max_overlap"])


def plate_stress(sample, Lx):
    """(sigma_yx, sigma_yy) read from the force of the grains on the top plate."""
    return float(sample.plate_fx[1]) / Lx, float(sample.plate_fy[1]) / Lx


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
    """Compaction to a dense random packing, output an engine checkpoint.

    thin_prep: loose random layer (:func:`prepare.loose_layer`) between the
    plates, no gravity; bottom plate fixed, top plate fixed in x and loaded
    with P Lx, for ``time``.
    deep_prep: the same loose layer under gravity 1; the top plate is loaded
    with P_e Lx (the engine's plates feel no gravity, so the pressure on the
    bed's surface is P_e).  With ``settle_fraction`` > 0 the plate is first held
    in place for ``settle_fraction * time`` while gravity settles the grains,
    then put on the bed and loaded (a gentler start for fragile settings).
    """

    writes_trajectory = False

    def __init__(self, scene, out, threads=1, prep=None):
        super().__init__(scene, out, threads, prep)
        self.deep = scene["kind"] == "deep_prep"
        p = scene["protocol"]
        self.n_total = steps(p["time"], self.dt)
        self.n_settle = steps(p["time"] * p["settle_fraction"], self.dt) if self.deep else 0
        # one log line per unit time, at least one unit per checkpoint interval
        self.chunk = max(1, min(steps(1.0, self.dt), steps(p["checkpoint_interval"], self.dt)))
        self.gravity = 1.0 if self.deep else 0.0
        self.pressure = scene["geometry"]["P_e" if self.deep else "P"]

    def initial_position(self):
        return {"done": 0, "stage": "settle" if self.n_settle > 0 else "compact"}

    def build(self):
        g, p = self.scene["geometry"], self.scene["protocol"]
        rng = np.random.default_rng(self.scene["seed"])
        state = prepare.loose_layer(g["n_grains"], self.Lx, g["polydispersity"], p["place_fraction"], rng,
                                    min_height=g["Ly"])
        dem = _engine()
        settings = make_settings(self.scene, self.threads, self.gravity)
        if self.n_settle > 0:
            top = dem.PlateControl("fixed", y_mode="fixed")
        else:
            top = dem.PlateControl("fixed", y_mode="load", y_value=self.pressure * self.Lx)
        return dem.Simulation(state, self.material, settings,
                              plates={BOTTOM: dem.PlateControl("fixed", y_mode="fixed"), TOP: top})

    def total_steps(self):
        return self.n_total

    def steps_done(self):
        return self.pos["done"]

    def advance(self):
        if self.pos["stage"] == "settle" and self.pos["done"] >= self.n_settle:
            self.sim = self._lower_top_plate()
            self.pos["stage"] = "compact"
            log(f"t = {self.sim.time:.4f}: top plate put on the settled bed and loaded with "
                f"P_e Lx = {self.pressure * self.Lx:g}")
        limit = self.n_settle if self.pos["stage"] == "settle" else self.n_total
        n = min(self.chunk, limit - self.pos["done"])
        self.run_steps(n)
        self.pos["done"] += n
        s = self.sim.sample(contacts=False)
        nu = _safe_packing(s, self.sim.state)
        self.log_sample(s, f"{self.pos['stage']:8s} nu(bulk) = {nu:.4f}")
        return self.pos["done"] >= self.n_total

    def _lower_top_plate(self):
        dem = _engine()
        state = prepare.with_top_plate_lowered(self.sim.state)
        plates = {BOTTOM: dem.PlateControl("fixed", y_mode="fixed"),
                  TOP: dem.PlateControl("fixed", y_mode="load", y_value=self.pressure * self.Lx)}
        return dem.Simulation(state, self.material, make_settings(self.scene, self.threads, self.gravity),
                              plates=plates)

    def finish(self, out):
        st = self.sim.state
        nu = prepare.packing_fraction(st.y, st.radius, st.body, st.Lx)
        psi_g, psi_l = prepare.bond_order(st.x, st.y, st.radius, st.body, st.Lx)
        self.sim.checkpoint(out)
        log(f"prepared: packing fraction (bulk) = {nu:.4f}, bond order |<psi6>| = {psi_g:.3f}, "
            f"<|psi6|> = {psi_l:.3f}, layer top at y = {st.y[st.body == TOP].mean():.3f}")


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

def stationary(sigma_blocks, u_blocks, tolerance, m, u_floor):
    """Steady-state test on the last ``m`` blocks (m even), half against half.

    z-score of the shear stress: (mean of the second half - mean of the first
    half) / its standard error, the error from the scatter of the m block means
    about their half means (m - 2 degrees of freedom); for the velocity
    profile z_u^2 = sum over bins of the squared half differences / sum of
    their squared standard errors (each floored at ``u_floor``).
    Stationary when both are <= tolerance.
    Returns (stationary, z_sigma, z_u_rms).
    """
    if len(sigma_blocks) < m:
        return False, float("inf"), float("inf")
    h = m // 2
    s = np.asarray(sigma_blocks[-m:], float)
    u = np.asarray(u_blocks[-m:], float)

    def z(a):
        first, second = a[:h], a[h:]
        resid = np.concatenate([first - first.mean(0), second - second.mean(0)])
        dof = max(m - 2, 1)
        sd = np.sqrt(np.sum(resid ** 2, axis=0) / dof)
        return (second.mean(0) - first.mean(0)), sd * math.sqrt(2.0 / h)

    ds, se = z(s)
    z_s = abs(ds) / se if se > 0 else (0.0 if ds == 0 else float("inf"))
    du, seu = z(u)
    # pooled over bins (a ratio of sums): per-bin errors from m - 2 degrees of
    # freedom are too noisy to divide by one at a time
    z_u = float(np.sqrt(np.sum(du ** 2) / np.sum(seu ** 2 + u_floor ** 2)))
    return bool(z_s <= tolerance and z_u <= tolerance), float(z_s), z_u


class DeepRun(Protocol):
    """Deep layer under gravity (Sec. VI): transient to a steady state, then a window.

    Bottom plate fixed; top plate loaded with P_e Lx (plates feel no gravity) and
    driven in x at velocity V (y free) or by the force F_t.  The transient runs
    in blocks of block_time, sampling the plate stress and the velocity profile
    (bins of bin_height, by centre) every sample_interval in memory, and
    writes one frame (phase 0) per block.  It ends when :func:`stationary`
    holds for the last steady_blocks blocks or after max_time; then frames
    (phase 1) are written every sample_interval for ``window``.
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
        self.drive = g["drive"]
        self.F = g.get("F_t", 0.0) if self.drive == "force" else 0.0

    def extra_attrs(self):
        g = self.scene["geometry"]
        drive = {"V": g["V"]} if self.drive == "velocity" else {"F_t": g["F_t"]}
        return {"run": g["run"], "P_e": g["P_e"], "drive": self.drive, **drive,
                "transient_sampling": "one frame (phase 0) at the end of every block"}

    def build(self):
        sim = self.from_prep(gravity=1.0)
        self.load = self.scene["geometry"]["P_e"] * self.Lx  # plates feel no gravity in the engine
        self.apply_controls(sim)
        return sim

    def apply_controls(self, sim):
        dem = _engine()
        top = dem.PlateControl("velocity", self.scene["geometry"]["V"], y_mode="load", y_value=self.load) \
            if self.drive == "velocity" else dem.PlateControl("force", self.F, y_mode="load", y_value=self.load)
        sim.set_plate(BOTTOM, dem.PlateControl("fixed", y_mode="fixed"))
        sim.set_plate(TOP, top)

    def resume(self, slot, frames, position):
        super().resume(slot, frames, position)
        self.load = position["load"]
        self.apply_controls(self.sim)

    def initial_position(self):
        st = self.sim.state
        top = float(np.max(st.y[st.body == TOP]))
        nbins = int(math.ceil(top / self.scene["protocol"]["bin_height"])) + 2
        return {"stage": "transient", "t0": self.sim.time, "block": 0, "sample": 0, "sigma": [], "u": [],
                "acc_sigma": 0.0, "acc_u": [0.0] * nbins, "acc_n": [0] * nbins, "steady_time": None,
                "steady_reached": 0, "z": [], "load": self.load}

    def total_steps(self):
        return (self.max_blocks * self.per_block + self.n_window) * self.n_interval

    def steps_done(self):
        pos = self.pos
        if pos["stage"] == "transient":
            return (pos["block"] * self.per_block + pos["sample"]) * self.n_interval
        return (len(pos["sigma"]) * self.per_block + pos["sample"]) * self.n_interval

    def labels_now(self, phase):
        return {"applied_fx": [0.0, self.F], "applied_fy": [0.0, -self.load], "phase": phase}

    def advance(self):
        pos = self.pos
        p = self.scene["protocol"]
        self.run_steps(self.n_interval)
        if pos["stage"] == "production":
            s = self.sim.sample(contacts=True)
            self.writer.append(s, self.labels_now(1))
            pos["sample"] += 1
            if pos["sample"] % max(1, self.per_block) == 0 or pos["sample"] >= self.n_window:
                self.log_sample(s, f"production {pos['sample']}/{self.n_window}")
            return pos["sample"] >= self.n_window
        last = pos["sample"] + 1 == self.per_block
        s = self.sim.sample(contacts=last)
        syx, _ = plate_stress(s, self.Lx)
        pos["acc_sigma"] += syx
        free = self.sim.state.body == 0
        bins = np.clip((np.asarray(s.y)[free] / p["bin_height"]).astype(int), 0, len(pos["acc_u"]) - 1)
        acc_u = np.asarray(pos["acc_u"]) + np.bincount(bins, weights=np.asarray(s.vx)[free],
                                                       minlength=len(pos["acc_u"]))
        acc_n = np.asarray(pos["acc_n"]) + np.bincount(bins, minlength=len(pos["acc_n"]))
        pos["acc_u"], pos["acc_n"] = acc_u.tolist(), acc_n.astype(int).tolist()
        pos["sample"] += 1
        if not last:
            return False
        self.writer.append(s, self.labels_now(0))
        pos["sigma"].append(pos["acc_sigma"] / self.per_block)
        n = np.maximum(acc_n, 1)
        pos["u"].append((acc_u / n).tolist())
        pos["acc_sigma"], pos["acc_u"], pos["acc_n"] = 0.0, [0.0] * len(acc_u), [0] * len(acc_n)
        pos["block"] += 1
        pos["sample"] = 0
        umax = float(np.max(np.abs(pos["u"][-1]))) if pos["u"] else 0.0
        ok, z_s, z_u = stationary(pos["sigma"], pos["u"], p["steady_tolerance"], p["steady_blocks"],
                                  1e-3 * umax + 1e-9)
        pos["z"].append([z_s, z_u])
        self.log_sample(s, f"block {pos['block']:3d} <sigma_yx> = {pos['sigma'][-1]:9.3f} "
                           f"z_sigma = {z_s:6.2f} z_u = {z_u:6.2f}")
        if ok or pos["block"] >= self.max_blocks:
            pos["stage"] = "production"
            pos["steady_time"] = self.sim.time
            pos["steady_reached"] = int(ok)
            log(f"{'steady state' if ok else 'max_time reached without a steady state'} at "
                f"t = {self.sim.time:.4f} ({pos['block']} blocks); production window of "
                f"{p['window']} starts")
        return False

    def final_attrs(self):
        pos = self.pos
        return {"steady_time": pos["steady_time"], "steady_start": pos["steady_time"],
                "steady_reached": pos["steady_reached"], "drive_start_time": pos["t0"],
                "transient_blocks": len(pos["sigma"]), "transient_sigma_yx": pos["sigma"],
                "transient_z": pos["z"], "top_plate_load": self.load}


PROTOCOLS = {"thin_prep": Preparation, "deep_prep": Preparation, "thin_ramp": ThinRamp,
             "relax": Relaxation, "deep": DeepRun}
