"""Engine-only accuracy probes: a two-disk head-on collision and energy drift.

Analytic head-on collision of two disks of effective mass m_e (docs/physics.md
section 2), overlap delta(t) = (v0/omega) exp(-gamma_n t) sin(omega t) with
omega = sqrt(k_n/m_e - gamma_n^2):

- unclamped law: the contact ends at delta = 0, t_c = pi/omega,
  e = exp(-gamma_n t_c);
- clamped law (F_n >= 0): the force ends when k_n delta + 2 gamma_n m_e delta' = 0,
  at omega t_F = pi - atan2(2 gamma_n omega, omega^2 - gamma_n^2), and
  e = exp(-gamma_n t_F) |omega cos(omega t_F) - gamma_n sin(omega t_F)| / omega.

The measured duration is the time between the zero crossings (linear
interpolation between steps) of the overlap (unclamped) or of the overlap and
then of the unclamped force law (clamped); e is the ratio of the separation and
approach speeds once the disks are apart.
"""

import math
import warnings

import numpy as np

from grainflow.study.common import Cost, measure

#: relative approach speed of the collision (d / sqrt(d/g)); max overlap v0/omega ~ 1.6e-3 d
APPROACH_SPEED = 1.0
#: fractional offsets of the first touch within a step, averaged over (removes the phase luck)
PHASES = (0.125, 0.375, 0.625, 0.875)


def analytic_collision(material, m_e=0.5, clamp=None):
    """Analytic (t_c, e) of a head-on collision of a pair of effective mass ``m_e``.

    material: :class:`grainflow.dem.Material`; clamp: override of
    ``material.clamp_fn`` (None keeps it).  Returns the contact (force) duration
    and the restitution coefficient (formulas in the module docstring).
    """
    clamp = material.clamp_fn if clamp is None else clamp
    g = material.gamma_n
    w = math.sqrt(material.k_n / m_e - g * g)
    if not clamp or g == 0.0:
        t = math.pi / w
        return t, math.exp(-g * t)
    t = (math.pi - math.atan2(2.0 * g * w, w * w - g * g)) / w
    e = math.exp(-g * t) * abs(w * math.cos(w * t) - g * math.sin(w * t)) / w
    return t, e


def _crossing(t0, f0, t1, f1):
    """Time where the linear interpolant of f between (t0, f0) and (t1, f1) is zero."""
    return t0 + (t1 - t0) * f0 / (f0 - f1)


def head_on_collision(material, dt, integrator, phase=0.5, radius=0.5):
    """Simulate one head-on collision of two equal free disks; return (t_c, e, Cost).

    material: Material; dt: time step; integrator: "verlet" | "gear"; phase in
    [0, 1): where within a step the disks first touch; radius: disk radius (d).
    No gravity, no plates, periodic x with room to spare.
    """
    from grainflow.dem import EngineSettings, Simulation, make_state

    if not 0.0 <= phase < 1.0:
        raise ValueError(f"phase = {phase} out of range: allowed 0 <= phase < 1")
    Lx = 20.0
    v0 = APPROACH_SPEED
    lead = 20  # steps of free flight before the touch
    gap = v0 * dt * (lead + phase)
    x1 = 0.5 * Lx - radius - 0.5 * gap
    x2 = 0.5 * Lx + radius + 0.5 * gap
    state = make_state([x1, x2], [5.0, 5.0], [radius, radius], Lx,
                       vx=np.array([0.5 * v0, -0.5 * v0]), vy=np.zeros(2))
    m = state.mass
    m_e = m[0] * m[1] / (m[0] + m[1])
    w0 = math.sqrt(material.k_n / m_e)
    settings = EngineSettings(dt=dt, integrator=integrator, skin=0.2, threads=1, gravity=0.0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # dt > t_c/20: what the study measures
        sim = Simulation(state, material, settings, plates={})
    cost = Cost()
    times, gaps, forces = [], [], []
    clamp = bool(material.clamp_fn)
    t_expect = math.pi / w0
    nmax = lead + int(4 * t_expect / dt) + 10
    with measure(cost):
        sim.run(lead - 2)
        for _ in range(nmax):
            s = sim.sample(contacts=False)
            overlap = 2 * radius - (s.x[1] - s.x[0])
            closing = s.vx[0] - s.vx[1]  # d(overlap)/dt
            times.append(s.time)
            gaps.append(overlap)
            forces.append(material.k_n * overlap + 2.0 * material.gamma_n * m_e * closing)
            if len(gaps) > 3 and overlap < 0 and max(gaps) > 0 and gaps[-2] < 0:
                break
            sim.run(1)
    cost.particle_steps = 2.0 * sim.step
    times, gaps, forces = map(np.asarray, (times, gaps, forces))
    inside = np.flatnonzero(gaps > 0)
    if inside.size == 0:
        raise RuntimeError(f"head-on collision at dt = {dt}: the disks never touched")
    k0, k1 = inside[0], inside[-1]
    t_start = _crossing(times[k0 - 1], gaps[k0 - 1], times[k0], gaps[k0])
    t_end = _crossing(times[k1], gaps[k1], times[k1 + 1], gaps[k1 + 1])
    if clamp and material.gamma_n > 0:
        neg = np.flatnonzero((forces[k0:k1 + 1] <= 0))
        if neg.size:
            k = k0 + neg[0]
            t_end = _crossing(times[k - 1], forces[k - 1], times[k], forces[k])
    s = sim.sample(contacts=False)
    e = (s.vx[1] - s.vx[0]) / v0
    return t_end - t_start, e, cost


def collision_errors(material, dt, integrator, phases=PHASES):
    """Mean measured (t_c, e) over touch phases and their cost.

    Returns dict(t_c, e, t_c_spread, e_spread, cost) where *_spread is the
    standard deviation over phases (the discretisation's phase dependence).
    """
    tcs, es, cost = [], [], Cost()
    for p in phases:
        tc, e, c = head_on_collision(material, dt, integrator, phase=p)
        tcs.append(tc)
        es.append(e)
        cost = cost + c
    return {"t_c": float(np.mean(tcs)), "e": float(np.mean(es)),
            "t_c_abs": float(np.mean(np.abs(np.asarray(tcs) - analytic_collision(material)[0]))),
            "e_abs": float(np.mean(np.abs(np.asarray(es) - analytic_collision(material)[1]))),
            "t_c_spread": float(np.std(tcs)), "e_spread": float(np.std(es)), "cost": cost}


def gas_box(n_grains, Lx, Ly, v_rms, seed, polydispersity=0.0):
    """Grains on a loose lattice between two rough plates, random velocities.

    n_grains free grains (diameters uniform in [1 - p/2, 1 + p/2]; default equal, so
    dt = t_c/10 of the mean pair is allowed) in rows of
    spacing 1.25 d, bottom plate chain at y = 0, top plate just above the last
    row; velocities Gaussian with rms speed ``v_rms``, spins 0.  Returns a State.
    """
    from grainflow.dem import make_state, plate_chain

    rng = np.random.default_rng(seed)
    spacing = 1.25
    per_row = int(Lx // spacing)
    if per_row < 1:
        raise ValueError(f"Lx = {Lx} out of range: allowed >= {spacing}")
    rows = -(-n_grains // per_row)
    k = np.arange(n_grains)
    x = (k % per_row + 0.5) * (Lx / per_row)
    y = 1.0 + 0.75 + (k // per_row) * spacing
    d = rng.uniform(1 - polydispersity / 2, 1 + polydispersity / 2, n_grains)
    y_top = 1.0 + 0.75 + (rows - 1) * spacing + 0.75 + 1.0
    y_top = max(y_top, Ly)
    bx, by, br, bb = plate_chain(Lx, 0.0, 1)
    tx, ty, tr, tb = plate_chain(Lx, y_top, 2)
    v = rng.normal(0.0, v_rms / math.sqrt(2), (n_grains, 2))
    xs = np.concatenate([x, bx, tx])
    ys = np.concatenate([y, by, ty])
    rs = np.concatenate([d / 2, br, tr])
    body = np.concatenate([np.zeros(n_grains, np.int8), bb, tb])
    vx = np.concatenate([v[:, 0], np.zeros(bx.size + tx.size)])
    vy = np.concatenate([v[:, 1], np.zeros(bx.size + tx.size)])
    return make_state(xs, ys, rs, Lx, body=body, vx=vx, vy=vy)


def total_energy(sample, state, k_n):
    """Kinetic (translation + rotation) energy of the free grains plus the elastic
    energy sum F_n^2 / (2 k_n) of the contacts (gamma_n = mu = 0: F_n = k_n delta_n)."""
    free = state.body == 0
    kin = 0.5 * np.sum(state.mass[free] * (sample.vx[free] ** 2 + sample.vy[free] ** 2))
    rot = 0.5 * np.sum(state.inertia[free] * sample.omega[free] ** 2)
    fn = np.asarray(sample.fn)
    return kin + rot + np.sum(fn * fn) / (2.0 * k_n)


def energy_drift(dt, integrator, n_grains, Lx, Ly, time, v_rms, seed, k_n=2e5, samples=40):
    """Energy conservation of an elastic frictionless gas between fixed rough plates.

    gamma_n = 0, mu = 0, no gravity; runs ``time`` and samples the total energy
    ``samples`` times.  Returns dict(drift = (E_end - E_0)/E_0,
    max_dev = max |E - E_0| / E_0, cost).
    """
    from grainflow.dem import EngineSettings, Material, PlateControl, Simulation

    material = Material(k_n=k_n, gamma_n=0.0, mu=0.0, clamp_fn=True)
    state = gas_box(n_grains, Lx, Ly, v_rms, seed)
    fixed = PlateControl("fixed", y_mode="fixed")
    settings = EngineSettings(dt=dt, integrator=integrator, skin=0.3, threads=1, gravity=0.0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        sim = Simulation(state, material, settings, plates={1: fixed, 2: fixed})
    nsteps = max(samples, int(round(time / dt)))
    per = max(1, nsteps // samples)
    energies = []
    cost = Cost()
    with measure(cost):
        energies.append(total_energy(sim.sample(contacts=True), state, k_n))
        for _ in range(samples):
            sim.run(per)
            energies.append(total_energy(sim.sample(contacts=True), state, k_n))
    cost.particle_steps = float(state.n) * per * samples
    energies = np.asarray(energies)
    e0 = energies[0]
    return {"drift": float((energies[-1] - e0) / e0),
            "max_dev": float(np.max(np.abs(energies - e0)) / e0), "cost": cost}
