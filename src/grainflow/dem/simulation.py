"""The engine's user-facing object: settings, plate controls, run, sample,
kick and checkpoint/resume (docs/interfaces.md section 1)."""

import json
import math
import os
import warnings
from dataclasses import asdict, dataclass

import numba
import numpy as np

from grainflow._numba import engine_flags, set_threads
from grainflow.dem import kernels as K
from grainflow.dem.layout import (
    BLOWUP_NAN, BLOWUP_OVERLAP, FX, FY, GEAR, INVI, INVM, MASS, NOT_CONCURRENT, NROW, OFFX, OFFY,
    OK, RAD, REBUILD, T0, T1, TQ, VERLET, X0, X1, X2, X_FIXED, X_FORCE, X_FREE, X_VELOCITY, Y0,
    Y1, Y2, Y_FIXED, Y_LOAD,
)
from grainflow.dem.material import MEAN_PAIR_ME, Material, check_time_step
from grainflow.dem.neighbors import max_cutoff, rebuild, slab_bounds, thread_rows
from grainflow.dem.state import BOTTOM, TOP, State

CHECKPOINT_FORMAT = 2
#: default of :attr:`EngineSettings.solid_age`: contacts stuck and older than
#: SOLID_AGE * t_c (mean pair) are "solid"
SOLID_AGE = 1.1


class BlowUpError(RuntimeError):
    """The simulation became unphysical (NaN or an overlap above the limit)."""


@dataclass(frozen=True)
class EngineSettings:
    """Numerical settings of a run.

    dt: time step (sqrt(d/g)); integrator: "verlet" or "gear"; skin: Verlet
    skin of the neighbour list (d); threads: most Numba threads to use (the
    run uses fewer where they do not pay, see :attr:`Simulation.threads_used`); gravity: g along
    -y acting on free grains (0 for none); max_overlap: blow-up threshold as a
    fraction of the pair's summed radii; grains_per_thread: fewest grains per
    thread (see below); plate_contact_mass: the plate-side mass in the
    effective mass m_e = m M / (m + M) of a grain-plate contact's damping:
    "body" (default) M is the mass of the plate body (:class:`PlateControl`
    ``mass``), since the plate moves as one rigid body, and infinite for a
    plate none of whose axes responds to forces (fixed or velocity-driven in
    x and fixed in y), so such a contact damps as against a wall; "grain"
    (the convention before 2026-12) M is the touching plate grain's own mass;
    solid_age: the age threshold t* in units of the mean pair's collision time
    t_c: a sample's contact is "solid" when it is stuck and older than
    solid_age * t_c (it classifies contacts only; the dynamics do not depend on it).
    """

    dt: float = 1e-4
    integrator: str = "verlet"
    skin: float = 0.3
    threads: int = 1
    gravity: float = 0.0
    max_overlap: float = 0.1
    #: the threaded loop runs one thread per at least this many grains: below
    #: it splitting the step (two barriers a step, slabs too thin to keep the
    #: threads apart) costs more than it saves (docs/benchmark.md).
    grains_per_thread: int = 2000
    plate_contact_mass: str = "body"
    solid_age: float = SOLID_AGE

    def __post_init__(self):
        if not (math.isfinite(self.dt) and self.dt > 0):
            raise ValueError(f"dt = {self.dt} out of range: allowed > 0")
        if self.integrator not in ("verlet", "gear"):
            raise ValueError(f"integrator = {self.integrator!r} not known: allowed 'verlet', 'gear'")
        if not (math.isfinite(self.skin) and self.skin > 0):
            raise ValueError(f"skin = {self.skin} out of range: allowed > 0")
        limit = numba.config.NUMBA_NUM_THREADS
        if not (isinstance(self.threads, (int, np.integer)) and 1 <= self.threads <= limit):
            raise ValueError(f"threads = {self.threads} out of range: allowed 1..{limit}")
        if not (math.isfinite(self.gravity) and self.gravity >= 0):
            raise ValueError(f"gravity = {self.gravity} out of range: allowed >= 0")
        if not (isinstance(self.grains_per_thread, (int, np.integer)) and self.grains_per_thread >= 1):
            raise ValueError(f"grains_per_thread = {self.grains_per_thread} out of range: allowed integer >= 1")
        if self.plate_contact_mass not in ("body", "grain"):
            raise ValueError(f"plate_contact_mass = {self.plate_contact_mass!r} not known: "
                             "allowed 'body', 'grain'")
        if not (math.isfinite(self.solid_age) and self.solid_age > 0):
            raise ValueError(f"solid_age = {self.solid_age} out of range: allowed > 0 (units of t_c)")
        if not (0 < self.max_overlap < 1):
            raise ValueError(f"max_overlap = {self.max_overlap} out of range: allowed 0 < max_overlap < 1")

    def to_dict(self):
        """Plain dict (JSON-serialisable)."""
        return asdict(self)


_X_MODES = {"fixed": X_FIXED, "free": X_FREE, "velocity": X_VELOCITY, "force": X_FORCE}
_Y_MODES = {"fixed": Y_FIXED, "load": Y_LOAD}


@dataclass(frozen=True)
class PlateControl:
    """How a rough plate moves.

    x_mode: "fixed" | "free" | "velocity" (x velocity held at x_value) |
    "force" (constant external force x_value along +x);
    y_mode: "fixed" | "load" (external force of magnitude y_value toward the
    bed: -y on the top plate, +y on the bottom one); mass: the mass M of the
    plate body (default: the sum of its grain masses), which the load and the
    grains' forces accelerate and which, by default, enters the damping of its
    contacts (see :attr:`EngineSettings.plate_contact_mass`).  Plates feel no
    gravity: the load is the whole external force on them, so a plate's
    weight is not part of the load unless it is included in ``y_value``.
    """

    x_mode: str
    x_value: float = 0.0
    y_mode: str = "fixed"
    y_value: float = 0.0
    mass: float = None

    def __post_init__(self):
        if self.x_mode not in _X_MODES:
            raise ValueError(f"x_mode = {self.x_mode!r} not known: allowed {sorted(_X_MODES)}")
        if self.y_mode not in _Y_MODES:
            raise ValueError(f"y_mode = {self.y_mode!r} not known: allowed {sorted(_Y_MODES)}")
        if not math.isfinite(self.x_value):
            raise ValueError(f"x_value = {self.x_value} must be finite")
        if not math.isfinite(self.y_value):
            raise ValueError(f"y_value = {self.y_value} must be finite")
        if self.y_mode == "load" and self.y_value < 0:
            raise ValueError(f"y_value = {self.y_value} out of range for y_mode 'load': allowed >= 0")
        if self.mass is not None and not (math.isfinite(self.mass) and self.mass > 0):
            raise ValueError(f"plate mass = {self.mass} out of range: allowed > 0")

    def to_dict(self):
        """Plain dict (JSON-serialisable)."""
        return asdict(self)


@dataclass
class Sample:
    """A snapshot (copies, original grain order).

    Per grain (N,): x, y, vx, vy, omega, theta.  Per plate (2,) for bodies
    (1, 2), NaN where absent: plate_x (x of the plate's first grain,
    unwrapped), plate_y (height of the plate's centre of mass, the
    mass-weighted mean y of its grains), plate_vx, plate_vy,
    plate_fx, plate_fy (force from the grains at this instant; external load
    excluded), plate_fx_mean, plate_fy_mean (the same force averaged over the
    plate_mean_span time units before this sample, see
    :meth:`Simulation.plate_reading`).
    Contacts (each pair once, ci < cj): ci, cj (int32), fn, ft (force on ci
    from cj is fn n + ft t, n from cj to ci), stuck, age, solid; None when
    sampled without contacts.
    """

    time: float
    step: int
    x: np.ndarray
    y: np.ndarray
    vx: np.ndarray
    vy: np.ndarray
    omega: np.ndarray
    theta: np.ndarray
    plate_x: np.ndarray
    plate_y: np.ndarray
    plate_vx: np.ndarray
    plate_vy: np.ndarray
    plate_fx: np.ndarray
    plate_fy: np.ndarray
    plate_fx_mean: np.ndarray = None
    plate_fy_mean: np.ndarray = None
    plate_mean_span: float = 0.0
    ci: np.ndarray = None
    cj: np.ndarray = None
    fn: np.ndarray = None
    ft: np.ndarray = None
    stuck: np.ndarray = None
    age: np.ndarray = None
    solid: np.ndarray = None


@dataclass
class PlateReading:
    """The plates at one instant, without any per-grain array (cheap).

    Per plate (2,) for bodies (1 bottom, 2 top), NaN where absent: x (x of
    the plate's first grain, unwrapped, d), y (height of the plate's centre of
    mass, d), vx, vy (sqrt(g d)), fx, fy (force of the grains on the plate at
    the last step, external load excluded, units m g), fx_mean, fy_mean (that
    force averaged over the ``span`` time units before this reading, see
    :meth:`Simulation.plate_reading`).  time, step: when.
    """

    time: float
    step: int
    x: np.ndarray
    y: np.ndarray
    vx: np.ndarray
    vy: np.ndarray
    fx: np.ndarray
    fy: np.ndarray
    fx_mean: np.ndarray
    fy_mean: np.ndarray
    span: float


class Simulation:
    """A 2D DEM run: grains, optional plates, contact law, integrator.

    state: initial :class:`State` (plate grains have body 1 or 2);
    material: :class:`Material`; settings: :class:`EngineSettings`;
    plates: {body: PlateControl} for every plate body present in the state.
    """

    def __init__(self, state, material, settings=None, plates=None):
        if not isinstance(state, State):
            raise ValueError(f"state must be a grainflow.dem.State, got {type(state).__name__}")
        if not isinstance(material, Material):
            raise ValueError(f"material must be a grainflow.dem.Material, got {type(material).__name__}")
        settings = EngineSettings() if settings is None else settings
        if not isinstance(settings, EngineSettings):
            raise ValueError(f"settings must be EngineSettings, got {type(settings).__name__}")
        plates = {} if plates is None else dict(plates)
        self.material = material
        self.settings = settings
        self._check_stability(state)
        self._init_arrays(state, plates)
        self._rebuild()
        self._initial_forces()

    # ------------------------------------------------------------------ setup
    def _check_stability(self, state):
        mat, s = self.material, self.settings
        free = state.body == 0
        mf = state.mass[free] if free.any() else state.mass
        mp = state.mass[~free]
        me_max = mf.max() / 2.0
        me_min = mf.min() / 2.0
        if mp.size:
            me_max = max(me_max, mf.max() * mp.max() / (mf.max() + mp.max()))
            me_min = min(me_min, mf.min() * mp.min() / (mf.min() + mp.min()))
        t_c = check_time_step(mat, s.dt, me_min, me_max)
        if s.dt > t_c / 20:
            warnings.warn(f"dt = {s.dt} is above t_c/20 = {t_c / 20:.6g} (t_c = {t_c:.6g}): "
                          "collisions are resolved with fewer than 20 steps", stacklevel=3)
        cut, _ = max_cutoff(state.radius, state.body, s.skin)
        if state.Lx < 2 * cut:
            raise ValueError(f"Lx = {state.Lx} too small: must be >= 2 x the interaction range "
                             f"{cut:.4g} (largest R_i + R_j + skin) for the minimum image")

    def _init_arrays(self, state, plates):
        n = state.n
        pa = np.zeros((NROW, n))
        pa[X0], pa[X1] = state.x, state.vx
        pa[Y0], pa[Y1] = state.y, state.vy
        pa[T0], pa[T1] = state.theta, state.omega
        pa[RAD], pa[MASS] = state.radius, state.mass
        pa[INVM], pa[INVI] = 1.0 / state.mass, 1.0 / state.inertia
        self._pa = pa
        self._body = state.body.astype(np.int8).copy()
        self._pid = np.arange(n, dtype=np.int64)
        self._start = np.zeros(n + 1, np.int64)
        self._nbr = np.zeros(0, np.int32)
        self._cdt = np.zeros(0)
        self._ct0 = np.zeros(0)
        self._cfn = np.zeros(0)
        self._cst = np.zeros(0, np.uint8)
        self._Lx = state.Lx
        self._clock = np.array([state.time])
        self._stepc = np.array([state.step], np.int64)
        self._pq = np.zeros((2, 2, 6))
        self._pinvm = np.zeros(2)
        self._pmode = np.zeros((2, 2), np.int64)
        self._pext = np.zeros((2, 2))
        self._pf = np.zeros((2, 2))
        self._pimp = np.zeros((2, 2))
        self._pnimp = np.zeros(1, np.int64)
        self._controls = {}
        present = sorted(set(np.unique(state.body).tolist()) - {0})
        unknown = set(plates) - {BOTTOM, TOP}
        if unknown:
            raise ValueError(f"plates has bodies {sorted(unknown)}: allowed 1 (bottom), 2 (top)")
        missing = [b for b in present if b not in plates]
        if missing:
            raise ValueError(f"state has plate bodies {missing} without a PlateControl in plates")
        extra = [b for b in plates if b not in present]
        if extra:
            raise ValueError(f"plates has controls for bodies {extra} that have no grains in the state")
        self._plate_mass_default = {}
        for b in present:
            idx = np.nonzero(state.body == b)[0]
            p = b - 1
            x0 = state.x[idx[0]]
            y0 = np.average(state.y[idx], weights=state.mass[idx])  # centre of mass
            pa[OFFX, idx] = np.mod(state.x[idx] - x0, state.Lx)
            pa[OFFY, idx] = state.y[idx] - y0
            self._pq[p, 0, 0] = x0
            self._pq[p, 1, 0] = y0
            self._pq[p, 0, 1] = state.vx[idx].mean()
            self._pq[p, 1, 1] = state.vy[idx].mean()
            self._plate_mass_default[b] = float(state.mass[idx].sum())
            self._apply_control(b, plates[b])
        self._update_threads_layout()

    def _apply_control(self, body, control):
        if not isinstance(control, PlateControl):
            raise ValueError(f"plate {body} control must be a PlateControl, got {type(control).__name__}")
        p = body - 1
        mass = control.mass if control.mass is not None else self._plate_mass_default[body]
        self._pinvm[p] = 1.0 / mass
        self._pmode[p, 0] = _X_MODES[control.x_mode]
        self._pmode[p, 1] = _Y_MODES[control.y_mode]
        self._pext[p, 0] = control.x_value if control.x_mode == "force" else 0.0
        sign = -1.0 if body == TOP else 1.0
        self._pext[p, 1] = sign * control.y_value if control.y_mode == "load" else 0.0
        q = self._pq[p]
        if control.x_mode == "velocity":
            q[0, 1] = control.x_value
            q[0, 2:] = 0.0
        elif control.x_mode == "fixed":
            q[0, 1:] = 0.0
        if control.y_mode == "fixed":
            q[1, 1:] = 0.0
        self._controls[body] = control

    def _plate_index(self):
        idx = [np.nonzero(self._body == b)[0] for b in (BOTTOM, TOP)]
        # plate grains in original order, so plate force sums do not depend on the cell sort
        idx = [i[np.argsort(self._pid[i], kind="stable")] for i in idx]
        self._pidx = np.concatenate(idx).astype(np.int64)
        self._pptr = np.array([0, idx[0].size, idx[0].size + idx[1].size], np.int64)
        for p in range(2):
            sel = self._pidx[self._pptr[p]:self._pptr[p + 1]]
            self._pa[X1, sel] = self._pq[p, 0, 1]
            self._pa[Y1, sel] = self._pq[p, 1, 1]
            self._pa[INVM, sel] = self._contact_inverse_mass(p, sel)

    def _contact_inverse_mass(self, p, sel):
        """1/M that the contacts of plate p's grains ``sel`` use in m_e (the INVM
        row of a plate grain holds it; the plate itself moves with 1/pinvm)."""
        if self.settings.plate_contact_mass == "grain":
            return 1.0 / self._pa[MASS, sel]
        responds = K._plate_integrated(self._pmode, p, 0) or K._plate_integrated(self._pmode, p, 1)
        return self._pinvm[p] if responds else 0.0

    def _params(self):
        mat, s = self.material, self.settings
        prm = np.zeros(9)
        prm[K.P_DT] = s.dt
        prm[K.P_KN] = mat.k_n
        prm[K.P_KT] = mat.k_t
        prm[K.P_GN] = mat.gamma_n
        prm[K.P_MU] = mat.mu
        prm[K.P_G] = s.gravity
        prm[K.P_MAXOV] = s.max_overlap
        prm[K.P_HSKIN2] = (0.5 * s.skin) ** 2
        prm[K.P_LX] = self._Lx
        iprm = np.zeros(2, np.int64)
        iprm[K.I_INTEG] = GEAR if s.integrator == "gear" else VERLET
        iprm[K.I_CLAMP] = 1 if mat.clamp_fn else 0
        return prm, iprm

    def _update_threads_layout(self):
        self._prm, self._iprm = self._params()
        self._rmax_free = max_cutoff(self._pa[RAD], self._body, self.settings.skin)[1]

    def _rebuild(self):
        (self._pa, self._body, self._pid, self._start, self._nbr, self._cdt, self._ct0,
         self._cfn, self._cst) = rebuild(self._pa, self._body, self._pid, self._start, self._nbr,
                                         self._cdt, self._ct0, self._cfn, self._cst, self._Lx,
                                         float(self.settings.skin), self._rmax_free,
                                         self.threads_used)
        self._plate_index()
        self.n_rebuilds = getattr(self, "n_rebuilds", 0) + 1
        self._split_pairs()

    @property
    def threads_used(self):
        """Threads the run uses: settings.threads, but at most one per
        settings.grains_per_thread grains (deterministic for a given count)."""
        return max(1, min(self.settings.threads, self._pa.shape[1] // self.settings.grains_per_thread))

    def _split_pairs(self):
        """Slabs of the pair list for the threaded force loop, and the grains
        and plates each thread moves (none on one thread)."""
        threads = self.threads_used
        if threads > 1:
            self._slabs, lo, hi = slab_bounds(self._pa, self._start, self._nbr, self._Lx, threads)
            self._rows, self._powner = thread_rows(self._body, self._pidx, self._pptr, self._slabs,
                                                   lo, hi)

    def _initial_forces(self):
        nbad = K.evaluate_forces(self._pa, self._start, self._nbr, self._cdt, self._ct0, self._cfn,
                                 self._cst, self._prm, self._iprm, float(self._clock[0]))
        if nbad:
            raise BlowUpError(f"step {self.step}: {nbad} initial overlaps exceed max_overlap = "
                              f"{self.settings.max_overlap} of the pair's summed radii")
        free = self._body == 0
        pa = self._pa
        pa[X2] = np.where(free, pa[FX] * pa[INVM], 0.0)
        pa[Y2] = np.where(free, pa[FY] * pa[INVM] - self.settings.gravity, 0.0)
        pa[T0 + 2] = np.where(free, pa[TQ] * pa[INVI], 0.0)
        for p in range(2):
            sel = self._pidx[self._pptr[p]:self._pptr[p + 1]]
            if sel.size:
                self._pf[p, 0] = pa[FX, sel].sum()
                self._pf[p, 1] = pa[FY, sel].sum()
                for a in range(2):
                    if K._plate_integrated(self._pmode, p, a):
                        self._pq[p, a, 2] = (self._pf[p, a] + self._pext[p, a]) * self._pinvm[p]

    # ---------------------------------------------------------------- running
    def run(self, nsteps):
        """Advance nsteps steps; raises BlowUpError naming the step on NaN or an
        overlap above max_overlap * (R_i + R_j)."""
        nsteps = int(nsteps)
        if nsteps < 0:
            raise ValueError(f"nsteps = {nsteps} out of range: allowed >= 0")
        threads = self.threads_used
        set_threads(threads)
        remaining = nsteps
        mid = False
        while remaining > 0:
            args = (self._pa, self._body, self._start, self._nbr, self._cdt, self._ct0, self._cfn,
                    self._cst, self._pq, self._pinvm, self._pmode, self._pext, self._pf,
                    self._pimp, self._pnimp, self._pidx, self._pptr, self._prm, self._iprm,
                    self._clock, self._stepc, remaining, mid)
            if threads > 1:
                status, done, info = K.advance_threads(*args, self._slabs, self._rows,
                                                           self._powner)
            else:
                status, done, info = K.advance(*args)
            remaining -= done
            mid = False
            if status == OK:
                continue
            if status == REBUILD:
                self._rebuild()
                mid = True
                continue
            step = self.step + 1
            if status == BLOWUP_NAN:
                raise BlowUpError(f"step {step} (t = {self.time + self.settings.dt:.6g}): "
                                  "non-finite position (NaN or inf)")
            if status == BLOWUP_OVERLAP:
                raise BlowUpError(f"step {step} (t = {self.time + self.settings.dt:.6g}): {info} "
                                  f"contact(s) overlap by more than max_overlap = "
                                  f"{self.settings.max_overlap} of R_i + R_j: the impacts are too "
                                  "hard for the contact stiffness (a drive far above yield has "
                                  "no steady state and keeps accelerating); lower the drive or "
                                  "raise k_n, or raise max_overlap if such overlaps are meant")
            if status == NOT_CONCURRENT:
                raise RuntimeError(
                    f"the {threads} threads of the step loop did not run at once (Numba threading "
                    f"layer {numba.threading_layer()!r}); nothing was done: use the 'omp' or "
                    "'workqueue' layer (NUMBA_THREADING_LAYER) or threads = 1")
            raise RuntimeError(f"unknown engine status {status}")
        return self

    def set_plate(self, body, control):
        """Change the control of plate ``body`` (1 bottom, 2 top)."""
        if body not in self._controls:
            raise ValueError(f"body = {body} has no plate in this simulation "
                             f"(plates: {sorted(self._controls)})")
        self._apply_control(body, control)
        self._plate_index()

    def kick(self, fraction, amplitude, seed):
        """Add to round(fraction * N_free) randomly chosen free grains a velocity
        of magnitude ``amplitude`` in a uniformly random direction; returns the
        chosen grain ids (original order)."""
        if not (0 <= fraction <= 1):
            raise ValueError(f"fraction = {fraction} out of range: allowed 0..1")
        if not (math.isfinite(amplitude) and amplitude >= 0):
            raise ValueError(f"amplitude = {amplitude} out of range: allowed >= 0")
        rng = np.random.default_rng(seed)
        body_orig = np.empty_like(self._body)
        body_orig[self._pid] = self._body
        free = np.nonzero(body_orig == 0)[0]
        count = int(round(fraction * free.size))
        chosen = np.sort(rng.choice(free, size=count, replace=False))
        angle = rng.uniform(0.0, 2.0 * np.pi, size=count)
        inv = np.empty_like(self._pid)
        inv[self._pid] = np.arange(self._pid.size)
        k = inv[chosen]
        self._pa[X1, k] += amplitude * np.cos(angle)
        self._pa[Y1, k] += amplitude * np.sin(angle)
        return chosen

    # --------------------------------------------------------------- sampling
    @property
    def time(self):
        """Current time (sqrt(d/g))."""
        return float(self._clock[0])

    @property
    def step(self):
        """Number of steps taken since the initial state's step 0."""
        return int(self._stepc[0])

    @property
    def n(self):
        """Number of grains (plate grains included)."""
        return self._pa.shape[1]

    def _orig(self, row):
        out = np.empty(self.n)
        out[self._pid] = self._pa[row]
        return out

    @property
    def state(self):
        """The current State (a copy, original grain order)."""
        body = np.empty_like(self._body)
        body[self._pid] = self._body
        mass = self._orig(MASS)
        return State(x=self._orig(X0), y=self._orig(Y0), vx=self._orig(X1), vy=self._orig(Y1),
                     omega=self._orig(T1), radius=self._orig(RAD), mass=mass,
                     inertia=1.0 / self._orig(INVI), body=body, Lx=self._Lx, time=self.time,
                     step=self.step, theta=self._orig(T0))

    def collision_time(self):
        """Collision time t_c of the mean pair (m_e = 1/2)."""
        return self.material.collision_time(MEAN_PAIR_ME)

    def plate_reading(self, reset=True):
        """The plates' position, velocity and contact force, instant and mean, as a
        :class:`PlateReading` (a few numbers: no grain array is copied).

        The mean force is the force of the grains on each plate averaged over
        every step since the last reset (trapezoidal rule over the step ends,
        so exact for a force linear in time; with Verlet, the impulse the plate
        received divided by the span).  ``reset=True`` starts a new averaging
        interval at this instant.  The accumulator starts at construction, is
        checkpointed, and is reset only here (and by :meth:`sample`, which calls
        this).  With a span of 0 (no step since the reset) the mean is the
        instantaneous force, its limit.
        """
        present = [self._pptr[p + 1] > self._pptr[p] for p in range(2)]

        def plate(values):
            return np.array([v if ok else np.nan for v, ok in zip(values, present)])

        count = int(self._pnimp[0])
        mean = self._pimp / count if count else self._pf.copy()
        reading = PlateReading(time=self.time, step=self.step, x=plate(self._pq[:, 0, 0]),
                               y=plate(self._pq[:, 1, 0]), vx=plate(self._pq[:, 0, 1]),
                               vy=plate(self._pq[:, 1, 1]), fx=plate(self._pf[:, 0]),
                               fy=plate(self._pf[:, 1]), fx_mean=plate(mean[:, 0]),
                               fy_mean=plate(mean[:, 1]), span=count * self.settings.dt)
        if reset:
            self._pimp[:] = 0.0
            self._pnimp[0] = 0
        return reading

    def contact_counts(self):
        """Number of grains (free or plate) each grain touches now (int64, N,
        original order); one pass over the pair list, no other array copied."""
        return K.contact_counts(self._start, self._nbr, self._cst, self._pid)

    def sample(self, contacts=True, reset_mean=True):
        """Snapshot of the current state as a :class:`Sample` (copies).

        The plate mean forces cover the time since the previous reset (the
        previous sample by default); ``reset_mean=False`` leaves the averaging
        interval running (see :meth:`plate_reading`)."""
        p = self.plate_reading(reset=reset_mean)
        s = Sample(time=self.time, step=self.step, x=self._orig(X0), y=self._orig(Y0),
                   vx=self._orig(X1), vy=self._orig(Y1), omega=self._orig(T1), theta=self._orig(T0),
                   plate_x=p.x, plate_y=p.y, plate_vx=p.vx, plate_vy=p.vy,
                   plate_fx=p.fx, plate_fy=p.fy, plate_fx_mean=p.fx_mean,
                   plate_fy_mean=p.fy_mean, plate_mean_span=p.span)
        if contacts:
            npair = self._start[-1]
            rows = np.repeat(np.arange(self.n), np.diff(self._start))
            on = np.nonzero(self._cst[:npair] != 0)[0]
            a = self._pid[rows[on]]
            b = self._pid[self._nbr[on]]
            ci, cj = np.minimum(a, b), np.maximum(a, b)  # fn, ft do not change under i <-> j
            order = np.lexsort((cj, ci))
            on = on[order]
            s.ci = ci[order].astype(np.int32)
            s.cj = cj[order].astype(np.int32)
            s.fn = self._cfn[on].copy()
            s.ft = -self.material.k_t * self._cdt[on]
            s.stuck = self._cst[on] == 1
            s.age = self.time - self._ct0[on]
            s.solid = s.stuck & (s.age > self.settings.solid_age * self.collision_time())
        return s

    # ------------------------------------------------------------- checkpoint
    _ARRAYS = ("_pa", "_body", "_pid", "_start", "_nbr", "_cdt", "_ct0", "_cfn", "_cst", "_pq",
               "_pinvm", "_pmode", "_pext", "_pf", "_pimp", "_pnimp", "_clock", "_stepc")

    def checkpoint(self, path, notes=None):
        """Write everything needed for a bitwise resume to ``path`` (npz), whole
        or not at all (temporary file + os.replace).  ``notes``: a JSON-able dict
        the caller wants kept with the state (stored in the meta record, not read
        back by :meth:`from_checkpoint`)."""
        path = os.fspath(path)
        meta = {"format": CHECKPOINT_FORMAT, "Lx": self._Lx, "material": self.material.to_dict(),
                "settings": self.settings.to_dict(),
                "plates": {str(b): c.to_dict() for b, c in self._controls.items()},
                "plate_mass_default": {str(b): m for b, m in self._plate_mass_default.items()},
                "n_rebuilds": self.n_rebuilds, "engine": engine_flags()}
        if notes is not None:
            meta["notes"] = notes
        arrays = {name.lstrip("_"): getattr(self, name) for name in self._ARRAYS}
        tmp = f"{path}.tmp{os.getpid()}"
        try:
            with open(tmp, "wb") as fh:
                np.savez(fh, meta=np.array(json.dumps(meta)), **arrays)
                fh.flush()
                os.fsync(fh.fileno())
            os.replace(tmp, path)
        finally:
            if os.path.exists(tmp):
                os.remove(tmp)
        return path

    @classmethod
    def from_checkpoint(cls, path, threads=None):
        """Resume a Simulation written by :meth:`checkpoint` (bitwise identical
        continuation on the same machine and thread count).  ``threads``
        overrides the stored thread count (the continuation is then not
        bitwise identical to one with the old count)."""
        path = os.fspath(path)
        if not os.path.exists(path):
            raise FileNotFoundError(f"checkpoint {path} does not exist")
        try:
            with np.load(path, allow_pickle=False) as data:
                meta = json.loads(str(data["meta"]))
                arrays = {name: data[name.lstrip("_")].copy() for name in cls._ARRAYS}
        except (OSError, KeyError, ValueError) as err:
            raise ValueError(f"checkpoint {path} is unreadable or incomplete: {err}") from err
        if meta.get("format") != CHECKPOINT_FORMAT:
            raise ValueError(f"checkpoint {path} has format {meta.get('format')}, "
                             f"expected {CHECKPOINT_FORMAT}")
        self = cls.__new__(cls)
        self.material = Material(**meta["material"])
        settings = dict(meta["settings"])
        if threads is not None:
            settings["threads"] = int(threads)
        self.settings = EngineSettings(**settings)
        for name, value in arrays.items():
            setattr(self, name, value)
        self._Lx = float(meta["Lx"])
        self._plate_mass_default = {int(b): m for b, m in meta["plate_mass_default"].items()}
        self._controls = {int(b): PlateControl(**c) for b, c in meta["plates"].items()}
        self.n_rebuilds = meta["n_rebuilds"]
        self._update_threads_layout()
        self._plate_index()
        self._split_pairs()
        return self
