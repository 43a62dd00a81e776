"""Engine benchmark: a sheared dense bed, grainflow against LAMMPS in one invocation.

The scene (``shared/bench/README.md``): L_x = 50 periodic in x, N grains in all,
diameters uniform in [0.9, 1.1], SPEC contact law with mu = 0.3, dt = 1e-4,
gravity 1 along -y; the bottom row frozen (body 1, fixed); the top plate grains
one rigid body (body 2) free in y under the load P = 10 per unit length, not
rotating, dragged in x at V = 5.  Frozen-frozen and plate-plate pairs do not
interact.  Protocol: untimed warm-up, then a timed run; throughput is
N x steps / seconds with every grain counted.

Every measurement runs in its own process (``python -m grainflow.bench.harness
JSON``): Numba's thread count is fixed per process, and the RSS high-water
mark is then that of one run.  The bed is a LAMMPS data file, so LAMMPS
(:mod:`grainflow.bench.lammps`) starts from exactly the same configuration.
"""

from __future__ import annotations

import cProfile
import json
import os
import pstats
import subprocess
import sys
import time

import numpy as np

from grainflow.bench.ab import alternate_rounds, format_ratio_rows, ratio_rows, thread_env
from grainflow.bench.lammps import cache_dir, peak_rss_bytes
from grainflow.bench.lammps_data import LammpsData, disc_density_3d, read_lammps_data, write_lammps_data

#: N -> (untimed warm-up steps, timed steps), from shared/bench/README.md
PROTOCOL = {500: (10000, 100000), 5000: (10000, 2000), 20000: (2500, 1000)}

#: the bench scene; `material` in the form of grainflow.dem.material_from_config
SCENE = {
    "Lx": 50.0,
    "material": {"k_n": 2.0e5, "kt_over_kn": 1.0 / 3.0, "gamma_n": 16.7, "mu": 0.3, "clamp_fn": True},
    "dt": 1.0e-4,
    "skin": 0.3,
    "integrator": "verlet",
    "gravity": 1.0,
    "P": 10.0,
    "V": 5.0,
    "plate_gravity": False,  # the engine applies gravity to free grains only
}

def _scene_like(P, V, mu, e, **extra):
    """The bench scene with another load, drive and material (gamma_n from e for the mean pair)."""
    from grainflow.dem import Material

    gamma_n = Material.from_restitution(e, mu, k_n=SCENE["material"]["k_n"]).gamma_n
    material = dict(SCENE["material"], mu=mu, gamma_n=gamma_n)
    return dict(SCENE, P=P, V=V, material=material, **extra)


#: the study's own scenes on the bench geometry (L_x = 50, frozen bottom row, rigid top
#: plate, dt = 1e-4, skin 0.3): ``thin`` the thin layer (500 grains, P = 40, the thin
#: material mu = 0.5, e = 0.92, dragged slowly at V = 1: dense), ``deep`` the deep run
#: P10V5 (5000 grains, mu = 0.3, e = 0.82); name -> (scene builder, default N)
SCENES = {"bed": (lambda: SCENE, 5000),
          "thin": (lambda: _scene_like(40.0, 1.0, 0.5, 0.92), 500),
          "deep": (lambda: _scene_like(10.0, 5.0, 0.3, 0.82), 5000)}


def scene_named(name):
    """The scene dict of a bench scene name (see :data:`SCENES`)."""
    if name not in SCENES:
        raise ValueError(f"scene = {name!r} not known: allowed {sorted(SCENES)}")
    return SCENES[name][0]()


#: LAMMPS atom type -> grainflow body (1 mobile -> 0 free, 2 frozen row -> 1, 3 plate -> 2)
TYPE_TO_BODY = {1: 0, 2: 1, 3: 2}

#: diameters of the built beds: uniform in [D_MIN, D_MAX]
D_MIN, D_MAX = 0.9, 1.1
#: centre spacing of the rows of a built bed, and how far a grain may sit off the middle of
#: its two supports; ROW_SPACING - 2 POCKET_SHIFT > D_MAX leaves room within every row
ROW_SPACING, POCKET_SHIFT = 1.2, 0.045
#: restitution coefficient of the contacts while a built bed settles
SETTLE_E = 0.3
#: version of the bed builder, part of the cache file name (bump when build_bed changes)
BED_VERSION = 4


def protocol(n, steps=None, warmup=None):
    """(warm-up, timed steps) for a bed of n grains; overrides win; other n get 2e8 / n timed."""
    w, s = PROTOCOL.get(int(n), (max(1000, int(5e7 // n)), max(100, int(2e8 // n))))
    if steps is not None:
        if int(steps) < 1:
            raise ValueError(f"steps = {steps}: allowed >= 1")
        s = int(steps)
    if warmup is not None:
        if int(warmup) < 0:
            raise ValueError(f"warmup = {warmup}: allowed >= 0")
        w = int(warmup)
    return w, s


# ---------------------------------------------------------------------------
# beds


def deposit_bed(n, Lx=50.0, n_plate=None, seed=0):
    """A dense polydisperse bed built row by row, every grain in the pocket of two below.

    n: grains in all (bottom row, mobile grains, plate); Lx: box length, periodic;
    n_plate: plate grains, the last ones placed (default: two rows); seed: RNG
    seed of the diameters (uniform in [0.9, 1.1]).  Row 0 is the frozen bottom
    row: m = floor(Lx / ROW_SPACING) grains at spacing Lx / m resting on y = 0.
    Every later row has m grains, grain c resting in the pocket of the two grains
    below it (columns c, c+1 under an odd row, c-1, c under an even one): its
    centre is the upper intersection of the circles of radii R + R_1 and R + R_2
    about the supports, moved horizontally to within POCKET_SHIFT of its site of
    the triangular lattice of spacing Lx / m (so rows never overlap), and then
    lowered onto the higher support.  Most grains touch both supports, the rest
    have a small gap to one, so the engine's settling has little to compact.  Returns a
    :class:`LammpsData` (types 1 mobile, 2 bottom row, 3 plate; velocities zero).
    Raises RuntimeError if the deposit overlaps anywhere (a check; by construction
    it does not).
    """
    n = int(n)
    m = int(np.floor(Lx / ROW_SPACING))
    if m < 2:
        raise ValueError(f"Lx = {Lx}: allowed >= {2 * ROW_SPACING} (two grains per row)")
    n_plate = 2 * m if n_plate is None else int(n_plate)
    if n < m + n_plate + 1:
        raise ValueError(f"n = {n}: allowed >= {m + n_plate + 1} (bottom row {m} + plate {n_plate} + 1)")
    rng = np.random.default_rng(seed)
    d = rng.uniform(D_MIN, D_MAX, n)
    R = d / 2
    x = np.empty(n)
    y = np.empty(n)
    a = Lx / m
    x[:m] = (np.arange(m) + 0.5) * a
    y[:m] = R[:m]
    for i in range(m, n):
        r, c = divmod(i, m)
        base = (r - 1) * m
        j1, j2 = (base + c, base + (c + 1) % m) if r % 2 else (base + (c - 1) % m, base + c)
        x1, y1 = x[j1], y[j1]
        x2 = x1 + (x[j2] - x1) % Lx  # right support, unwrapped
        y2 = y[j2]
        s1, s2 = R[i] + R[j1], R[i] + R[j2]
        ex, ey = x2 - x1, y2 - y1
        dist = np.hypot(ex, ey)
        along = (s1 * s1 - s2 * s2 + dist * dist) / (2.0 * dist)
        up = np.sqrt(s1 * s1 - along * along)
        xp = x1 + (along * ex - up * ey) / dist
        # keep the rows regular: the pocket may sit off the grain's lattice site by at
        # most POCKET_SHIFT, then the grain rests on the higher support there
        site = x1 + ((c + 0.5 + 0.5 * (r % 2)) * a - x1) % Lx  # lattice site, unwrapped near x1
        xp = min(max(xp, site - POCKET_SHIFT), site + POCKET_SHIFT)
        y[i] = max(y1 + np.sqrt(max(s1 * s1 - (xp - x1) ** 2, 0.0)),
                   y2 + np.sqrt(max(s2 * s2 - (xp - x2) ** 2, 0.0)))
        x[i] = xp % Lx
    # a hair of clearance: contacts are created by gravity and the load, not by round-off
    y += 1e-9 * (np.arange(n) // m)
    types = np.ones(n, dtype=np.int32)
    types[:m] = 2
    types[n - n_plate:] = 3
    z = np.zeros(n)
    data = LammpsData(ids=np.arange(1, n + 1), type=types, diameter=d, density=disc_density_3d(d),
                      x=x, y=y, z=z, vx=z.copy(), vy=z.copy(), vz=z.copy(), omega=z.copy(),
                      box=(0.0, float(Lx), -0.5, float(y.max() + 2.0), -0.5, 0.5), n_types=3,
                      title=f"grainflow bench bed n={n} Lx={Lx} seed={seed} (deposited)",
                      image=np.zeros((n, 3), dtype=np.int32))
    worst = _min_gap(data)
    if worst < -1e-9:
        raise RuntimeError(f"deposit of n = {n} (seed {seed}) overlaps by {-worst:.3g}: "
                           f"increase ROW_SPACING = {ROW_SPACING}")
    return data


def _min_gap(data):
    """Smallest surface gap between any two grains of a bed (cell list over rows of height 1.2)."""
    Lx = data.Lx
    order = np.argsort(data.y)
    ys = data.y[order]
    worst = np.inf
    lo = 0
    for a in range(data.n):
        while ys[a] - ys[lo] > 1.2:
            lo += 1
        if lo == a:
            continue
        i = order[a]
        js = order[lo:a]
        dx = data.x[js] - data.x[i]
        dx -= Lx * np.round(dx / Lx)
        gap = np.hypot(dx, data.y[js] - data.y[i]) - (data.diameter[js] + data.diameter[i]) / 2
        worst = min(worst, float(gap.min()))
    return worst


def state_from_data(data, Lx=None):
    """A grainflow ``State`` from a bench bed (LAMMPS types 1, 2, 3 -> bodies 0, 1, 2).

    Positions are shifted so that x starts at 0 and wrapped into [0, Lx); masses
    follow the project's m = d^2 (the file's 3D density column is ignored).
    """
    from grainflow.dem import make_state

    Lx = data.Lx if Lx is None else float(Lx)
    unknown = sorted(set(np.unique(data.type)) - set(TYPE_TO_BODY))
    if unknown:
        raise ValueError(f"atom types {unknown} in the bed: allowed 1 (mobile), 2 (frozen row), 3 (plate)")
    body = np.array([TYPE_TO_BODY[int(t)] for t in data.type], dtype=np.int8)
    x = np.mod(data.x - data.box[0], Lx)
    return make_state(x, data.y.copy(), data.diameter / 2.0, Lx, body=body, vx=data.vx.copy(),
                      vy=data.vy.copy(), omega=data.omega.copy())


def data_from_state(state, template):
    """A :class:`LammpsData` with the positions and velocities of ``state`` (types from ``template``)."""
    x = np.asarray(state.x) + template.box[0]
    y = np.asarray(state.y)
    box = list(template.box)
    box[3] = max(box[3], float(y.max() + 2.0))
    z = np.zeros(len(x))
    return LammpsData(ids=template.ids.copy(), type=template.type.copy(),
                      diameter=template.diameter.copy(), density=template.density.copy(),
                      x=x, y=y.copy(), z=z, vx=np.asarray(state.vx).copy(),
                      vy=np.asarray(state.vy).copy(), vz=z.copy(), omega=np.asarray(state.omega).copy(),
                      box=tuple(box), n_types=template.n_types, title=template.title + ", settled",
                      image=np.zeros((len(x), 3), dtype=np.int32))


def make_simulation(data, scene=SCENE, threads=1, drive=True, material=None, plate_mass=None):
    """The bench ``Simulation`` for a bed: frozen bottom row, loaded top plate.

    drive: True drags the plate at V (the timed runs); False holds it still in x
    (settling).  threads: Numba threads of the engine.  material, plate_mass:
    overrides for settling (a material config dict; the top plate's mass).
    """
    from grainflow.dem import EngineSettings, PlateControl, Simulation, material_from_config

    state = state_from_data(data, scene["Lx"])
    material = material_from_config(scene["material"] if material is None else material)
    settings = EngineSettings(dt=scene["dt"], integrator=scene["integrator"], skin=scene["skin"],
                              threads=int(threads), gravity=scene["gravity"])
    load = scene["P"] * scene["Lx"]
    top = PlateControl("velocity", scene["V"] if drive else 0.0, y_mode="load", y_value=load,
                       mass=plate_mass)
    plates = {1: PlateControl("fixed", y_mode="fixed"), 2: top}
    return Simulation(state, material, settings, plates=plates)


def build_bed(n, scene=SCENE, seed=0, chunk=1000, v_settled=0.02, max_steps=None, threads=1,
              settle_e=SETTLE_E, log=None):
    """A settled bench bed of n grains: :func:`deposit_bed`, then settled by the engine.

    Settling only prepares the bed, so it uses a more dissipative contact
    (restitution ``settle_e``, the scene's mu and stiffness).  Phase 1: the plate
    is held still while gravity compacts the deposit (its regular rows are not
    stable: the grains slide into a dense random packing, the top falling by
    ~10 %).  Phase 2: the plate is lowered rigidly onto the settled surface (to
    first contact) and loaded with P L_x, with a mass of P L_x / g so that it
    does not slam into the bed; the grains settle under the load.  Each phase
    runs in chunks of ``chunk`` steps until the rms velocity of the free grains
    (and, in phase 2, the plate's |v_y|) are below ``v_settled``; RuntimeError
    after ``max_steps`` in a phase (default max(400000, 100 n): the column of
    n / L_x rows takes longer to collapse and calm down the taller it is; the
    N = 20000 bed, 400 rows, needed 360000-400000 steps of phase 1 and was
    built in 500 s on one thread).  ``log``: callable receiving a progress line
    per chunk.  Returns a LammpsData.
    """
    if max_steps is None:
        max_steps = max(400000, 100 * int(n))
    data = deposit_bed(n, scene["Lx"], seed=seed)
    mat = {k: v for k, v in scene["material"].items() if k != "gamma_n"}
    mat["e"] = float(settle_e)
    heavy = scene["P"] * scene["Lx"] / max(float(scene["gravity"]), 1e-300)
    m_plate = float(np.sum(data.diameter[data.type == 3] ** 2))
    free = data.type == 1
    for phase in (1, 2):
        if phase == 1:
            sim = make_simulation(data, scene, threads=threads, drive=False, material=mat)
            sim.set_plate(2, _held_plate())
        else:
            data = _lower_plate(data)
            sim = make_simulation(data, scene, threads=threads, drive=False, material=mat,
                                  plate_mass=max(heavy, m_plate))
        steps = 0
        while True:
            sim.run(int(chunk))
            steps += int(chunk)
            s = sim.sample(contacts=False)
            vrms = float(np.sqrt(np.mean(s.vx[free] ** 2 + s.vy[free] ** 2)))
            vplate = abs(float(s.plate_vy[1])) if phase == 2 else 0.0
            if log:
                log(f"settling n={n}, phase {phase}: step {steps}, v_rms = {vrms:.4f}, "
                    f"plate |v_y| = {vplate:.4f}")
            if vrms < v_settled and vplate < v_settled:
                break
            if steps >= max_steps:
                raise RuntimeError(f"bed of n = {n} not settled after {steps} steps of phase {phase}: "
                                   f"v_rms = {vrms:.3g}, plate |v_y| = {vplate:.3g}, "
                                   f"allowed < {v_settled}")
        data = data_from_state(sim.state, data)
    return data


def _held_plate():
    """Top plate held in place (phase 1 of :func:`build_bed`)."""
    from grainflow.dem import PlateControl

    return PlateControl("fixed", y_mode="fixed")


def _lower_plate(data, clearance=1e-3):
    """The bed with its plate (type 3) moved straight down to ``clearance`` above first contact."""
    Lx = data.Lx
    plate, free = data.type == 3, data.type == 1
    top = data.y[free].max()
    cand = free & (data.y > top - 3.0)
    R = data.diameter / 2
    dx = data.x[plate][:, None] - data.x[cand][None, :]
    dx -= Lx * np.round(dx / Lx)
    rs = R[plate][:, None] + R[cand][None, :]
    dy = data.y[plate][:, None] - data.y[cand][None, :]
    reach = np.abs(dx) < rs
    drop = dy - np.sqrt(np.where(reach, rs * rs - dx * dx, 0.0))
    drop = float(drop[reach].min()) - clearance if reach.any() else 0.0
    out = data_from_state_like(data)
    if drop > 0:
        out.y[plate] -= drop
    return out


def data_from_state_like(data):
    """A deep copy of a LammpsData."""
    return LammpsData(**{k: (v.copy() if isinstance(v, np.ndarray) else v)
                         for k, v in data.__dict__.items()})


def bed_file(n, init=None, seed=0, scene=SCENE, name="bed"):
    """Path of the bed to start from: ``init`` if given, else the cached engine-built bed.

    The built bed is cached as ``<cache>/bench/{name}{n}_seed{seed}_v{BED_VERSION}.data``
    (see :func:`grainflow.bench.lammps.cache_dir`; ``name``: the scene's name, whose
    load the bed settled under) and built on first use.
    """
    if init is not None:
        path = os.fspath(init)
        if not os.path.isfile(path):
            raise FileNotFoundError(f"--init bed not found: {path}")
        return path
    folder = os.path.join(cache_dir(), "bench")
    path = os.path.join(folder, f"{name}{int(n)}_seed{int(seed)}_v{BED_VERSION}.data")
    if not os.path.isfile(path):
        print(f"bench: building a settled bed of {n} grains -> {path}", file=sys.stderr)
        start = time.perf_counter()
        bed = build_bed(n, scene, seed=seed, log=lambda line: print(f"bench: {line}", file=sys.stderr))
        write_lammps_data(path, bed)
        print(f"bench: bed of {n} grains built in {time.perf_counter() - start:.0f} s", file=sys.stderr)
    return path


# ---------------------------------------------------------------------------
# measurement


def array_bytes(obj, _seen=None, _depth=0):
    """Bytes of all NumPy arrays reachable from ``obj`` (attributes, containers), each counted once."""
    seen = set() if _seen is None else _seen
    if id(obj) in seen or _depth > 6:
        return 0
    seen.add(id(obj))
    if isinstance(obj, np.ndarray):
        base = obj if obj.base is None else obj.base
        if obj is not base and isinstance(base, np.ndarray):
            return array_bytes(base, seen, _depth)
        return int(obj.nbytes)
    if isinstance(obj, (str, bytes, int, float, complex, bool, type(None))):
        return 0
    if isinstance(obj, dict):
        items = obj.values()
    elif isinstance(obj, (list, tuple, set, frozenset)):
        items = obj
    elif hasattr(obj, "__dict__") or hasattr(obj, "__slots__"):
        items = [getattr(obj, k) for k in getattr(obj, "__dict__", {})]
        items += [getattr(obj, k) for k in getattr(obj, "__slots__", ()) if hasattr(obj, k)]
    else:
        return 0
    return sum(array_bytes(v, seen, _depth + 1) for v in items)


def scratch_bytes(sim):
    """Bytes of the force kernel's scratch for ``sim``'s pair list now (the step
    loop allocates it per call, so ``array_bytes`` does not see it)."""
    from grainflow.dem import kernels as K

    return int(sum(a.nbytes for a in K.pair_scratch(sim._start, sim._pa)))


def time_grainflow(data_file, scene=SCENE, warmup=0, steps=100, threads=1, profile=0):
    """Time the bench scene in this process; returns the result dict.

    data_file: bench bed (LAMMPS data file); warmup, steps: untimed and timed
    step counts; threads: Numba threads (must not exceed NUMBA_NUM_THREADS);
    profile: if > 0, a further run of that many steps under cProfile, whose top
    functions by own time go into ``profile`` (name, seconds, calls, share).
    The dict has ``engine = "grainflow"``, ``n``, ``threads``, ``steps``,
    ``warmup``, ``seconds``, ``particle_steps_per_s``, ``peak_rss_bytes``,
    ``cpu_seconds`` (CPU time of the process in the timed run, all its threads)
    and ``particle_steps_per_cpu_s`` (on one thread, much less disturbed by
    other load on the machine than the wall-clock figure),
    ``threads_used`` (fewer than ``threads`` on a bed too small for them to
    pay, see EngineSettings.grains_per_thread),
    ``array_bytes`` and ``bytes_per_grain`` (NumPy arrays held by the
    Simulation plus the force kernel's scratch, :func:`scratch_bytes`),
    ``setup_seconds`` (reading, building, first step: compile or cache load),
    ``plate_vx`` (check that the drive held), ``contacts_per_grain`` (mean
    contacts of a grain at the end: dense or gas-like), ``vector_passes``
    (``grainflow.dem.simd.VECTOR_PASSES``); with profile, also
    ``kernels_us`` (one thread, :func:`kernel_breakdown`) or ``thread_split_us``
    (several, :func:`thread_split`).
    """
    from grainflow.dem import simd

    t0 = time.perf_counter()
    data = read_lammps_data(data_file)
    sim = make_simulation(data, scene, threads=threads, drive=True)
    sim.run(1)
    setup = time.perf_counter() - t0
    if warmup > 1:
        sim.run(int(warmup) - 1)
    start, cpu0 = time.perf_counter(), time.process_time()
    sim.run(int(steps))
    seconds, cpu = time.perf_counter() - start, time.process_time() - cpu0
    n = data.n
    nbytes = array_bytes(sim) + scratch_bytes(sim)
    sample = sim.sample(contacts=False)
    out = {"engine": "grainflow", "n": n, "threads": int(threads),
           "threads_used": int(sim.threads_used), "steps": int(steps),
           "warmup": int(warmup), "seconds": seconds, "particle_steps_per_s": n * steps / seconds,
           "cpu_seconds": cpu, "particle_steps_per_cpu_s": n * steps / cpu,
           "peak_rss_bytes": peak_rss_bytes(),
           "array_bytes": nbytes, "bytes_per_grain": nbytes / n, "setup_seconds": setup,
           "plate_vx": float(np.asarray(sample.plate_vx)[1]),
           "contacts_per_grain": float(np.mean(sim.contact_counts())),
           "vector_passes": bool(simd.VECTOR_PASSES)}
    if profile:
        out["profile"] = profile_run(sim, int(profile))
        reps = max(20, min(int(profile), 500))
        if threads == 1:
            out["kernels_us"] = kernel_breakdown(sim, reps=reps)
        elif sim.threads_used > 1:
            out["thread_split_us"] = thread_split(sim, reps=reps)
    return out


def profile_run(sim, steps, top=12):
    """Run ``steps`` steps under cProfile; the functions with the most own time.

    Returns a list of {"name", "seconds", "calls", "share"} (share of the
    profiled wall time), Numba kernels appearing under their Python names.
    """
    prof = cProfile.Profile()
    start = time.perf_counter()
    prof.enable()
    sim.run(steps)
    prof.disable()
    wall = time.perf_counter() - start
    stats = pstats.Stats(prof)
    rows = []
    for (fname, line, func), (cc, nc, tt, ct, callers) in stats.stats.items():
        where = "~" if fname == "~" else f"{os.path.basename(fname)}:{line}"
        rows.append({"name": f"{func} ({where})", "seconds": tt, "calls": nc, "share": tt / wall})
    rows.sort(key=lambda r: -r["seconds"])
    return rows[:top]


def kernel_breakdown(sim, reps=200, rounds=5):
    """Where a one-thread step's time goes: the engine's kernels timed one by one
    on copies of a running simulation's arrays, beside the step itself.

    A diagnostic for the engine developer.  The step: ``Simulation.run`` in
    ``rounds`` rounds of ``reps // rounds`` steps, the median round; the parts
    (:func:`call_us`, the same clock): ``forces`` (``pair_forces`` over all rows
    with the step's prebuilt scratch), ``verlet`` (``kick_drift_verlet``, the one
    pass over the grains a step makes: the kick of the step before and the drift
    of this one), ``pack`` (``pack_grains``: what the force kernel reads of the
    grains, packed after the moves) and the neighbour-list ``rebuild`` (one call).  CPU time of the
    calling thread, which other load on the machine disturbs less than wall
    time.  Returns a dict of microseconds per step: ``step`` (rebuilds
    included), ``forces``, ``verlet``, ``pack``, ``rebuild`` (one call) and
    ``rebuild_per_step`` (times the rebuild rate of the timed steps), ``other``
    (the rest: plates, the loop, calls), ``force_passes`` (:func:`force_passes`),
    and the ``pairs`` in the neighbour list and the ``contacts`` (touching pairs)
    per grain.  Uses engine internals, so it raises RuntimeError naming what is
    missing when the engine has changed shape.
    """
    try:
        from grainflow.dem import kernels as K
        from grainflow.dem.neighbors import rebuild

        pa, nbr = sim._pa, sim._nbr
        hist = (sim._cdt, sim._ct0, sim._cfn, sim._cst)
        n = pa.shape[1]
        # two copies: the Verlet pass moves the grains, the force kernel must not see it
        forces = _force_call(sim, 0, n, pa.copy(), tuple(a.copy() for a in hist))
        force_pa, force_scratch = forces[1][2], forces[1][-1]
        # the pack refills the force kernel's packed block from its own copy: the same values
        calls = {"forces": forces, "verlet": _verlet_call(sim, 0, n, pa.copy()),
                 "pack": (K.pack_grains, (0, n, force_pa, force_scratch[2]))}
        rebuild_args = (pa.copy(), sim._body.copy(), sim._pid.copy(), sim._start.copy(), nbr.copy(),
                        *(a.copy() for a in hist), sim._Lx, float(sim.settings.skin), sim._rmax_free)
    except (AttributeError, ImportError) as err:
        raise RuntimeError(f"kernel breakdown needs engine internals that are gone: {err}") from err
    per_round = max(1, int(reps) // rounds)
    before_steps, before_rebuilds = sim.step, sim.n_rebuilds
    step_us = call_us({"step": (sim.run, (per_round,))}, rounds, rounds)["step"] / per_round
    rebuild_rate = (sim.n_rebuilds - before_rebuilds) / max(sim.step - before_steps, 1)
    us = call_us(calls, reps, rounds)
    us.update(call_us({"rebuild": (rebuild, rebuild_args)}, max(rounds, int(reps) // 20), rounds))
    out = {"step": step_us, "forces": us["forces"], "verlet": us["verlet"], "pack": us["pack"],
           "force_passes": force_passes(sim, reps),
           "rebuild": us["rebuild"], "rebuild_per_step": us["rebuild"] * rebuild_rate,
           "rebuilds_per_1000_steps": 1000 * rebuild_rate,
           "pairs_per_grain": nbr.shape[0] / n, "contacts_per_grain": int((sim._cst != 0).sum()) / n}
    out["other"] = (out["step"] - out["forces"] - out["verlet"] - out["pack"]
                    - out["rebuild_per_step"])
    return out


def _force_call(sim, lo, hi, pa, hist):
    """(function, args) of ``sim``'s force kernel on rows lo..hi-1 of ``pa`` and
    ``hist`` (copies of its particle rows and pair history) with a scratch of its
    own, the history not advanced (h = 0): every call does the same work."""
    from grainflow.dem import kernels as K
    from grainflow.dem.layout import FX, FY, TQ

    prm = sim._prm
    return K.pair_forces, (lo, hi, pa, sim._start, sim._nbr, *hist, pa[FX], pa[FY], pa[TQ],
                           prm[K.P_LX], prm[K.P_KN], prm[K.P_KT], prm[K.P_GN], prm[K.P_MU],
                           sim.material.clamp_fn, 0.0, 0.0, prm[K.P_MAXOV],
                           K.pair_scratch(sim._start, pa))


def _verlet_call(sim, lo, hi, pa):
    """(function, args) of ``sim``'s Verlet pass (``kick_drift_verlet``, the one
    pass over the grains a step makes) on grains lo..hi-1 of ``pa`` (a copy of its
    particle rows)."""
    from grainflow.dem import kernels as K

    prm = sim._prm
    return K.kick_drift_verlet, (lo, hi, pa, sim._body, sim._pidx, K.plate_keep(sim._pidx),
                                 prm[K.P_DT], prm[K.P_G], prm[K.P_LX], prm[K.P_HSKIN2])


def force_passes(sim, reps=200):
    """CPU microseconds of each pass of the force kernel (``sort``, ``gather``,
    ``law``, ``scatter``, ``history``, see ``grainflow.dem.kernels.pair_forces``),
    each timed alone on copies of ``sim``'s arrays on this thread (:func:`call_us`)."""
    try:
        from grainflow.dem import kernels as K
        from grainflow.dem.layout import FX, FY, TQ

        pa, start, nbr, prm = sim._pa.copy(), sim._start, sim._nbr, sim._prm
        cdt, ct0, cfn, cst = (a.copy() for a in (sim._cdt, sim._ct0, sim._cfn, sim._cst))
    except (AttributeError, ImportError) as err:
        raise RuntimeError(f"force passes need engine internals that are gone: {err}") from err
    n, Lx = pa.shape[1], prm[K.P_LX]
    iscr, fscr, packed = K.pair_scratch(start, pa)
    u0 = np.uint64(0)
    nc = K._sort_pairs(0, n, packed, start, nbr, Lx, u0, iscr, fscr)
    end = np.uint64(nc)
    calls = {
        "sort": (K._sort_pairs, (0, n, packed, start, nbr, Lx, u0, iscr, fscr)),
        "gather": (K._gather_contacts, (packed, cdt, ct0, cst, 0.0, iscr[K.S_PAIR],
                                        iscr[K.S_I], iscr[K.S_J], fscr, u0, end)),
        "law": (K._contact_law, (fscr, u0, end, prm[K.P_KN], prm[K.P_KT], prm[K.P_GN],
                                 prm[K.P_MU], sim.material.clamp_fn, 0.0, prm[K.P_MAXOV])),
        "scatter": (K._scatter_contacts, (pa, pa[FX], pa[FY], pa[TQ], iscr[K.S_I], iscr[K.S_J],
                                          fscr, u0, end, u0)),
        "history": (K._store_history, (0, n, start, iscr, fscr, cdt, cfn, cst, u0, end)),
    }
    return call_us(calls, reps)


def call_us(calls, reps=200, rounds=5):
    """CPU microseconds of one call of each of ``calls`` (name -> (function,
    args)), on this thread: each called once (compiled, caches warm), then
    ``rounds`` rounds of ``reps // rounds`` calls of each, the median round
    kept (the CPU changes speed).  Thread CPU time, not the process's: a
    threaded run's idle worker threads spin a while.  Returns name -> us."""
    for fn, args in calls.values():
        fn(*args)
    per_round = max(1, int(reps) // rounds)
    times = {name: [] for name in calls}
    for _ in range(rounds):
        for name, (fn, args) in calls.items():
            t = time.thread_time()
            for _ in range(per_round):
                fn(*args)
            times[name].append((time.thread_time() - t) / per_round * 1e6)
    return {name: float(np.median(t)) for name, t in times.items()}


def thread_split(sim, reps=200):
    """Where a threaded step's time goes, for a simulation run on T > 1 threads:
    CPU microseconds of each thread's share of the step, each timed alone on
    this (one) thread on copies of ``sim``'s arrays (:func:`call_us`), less
    what calling its kernel from Python costs (the same call on no rows:
    ``call``, one figure for the slabs and one for the moves), which the
    threads of the step loop do not pay.

    Returns a dict: ``slabs`` (the force kernel on each of the 2T slabs of the
    pair list), ``moves`` (each thread's Verlet pass over its grains),
    ``phases`` (the slowest thread of each of the step's two phases, which
    end at a barrier: slab 2c, then slab 2c+1 and the move of thread c, see
    ``grainflow.dem.kernels.advance_threads``), ``step`` (their sum: the
    threaded step on a machine that runs T threads each as fast as one alone,
    before the barriers' cost), ``serial`` (all of
    the shares in a row) and ``speedup`` (serial / step).  Raises RuntimeError
    on a one-thread run or where the engine internals it uses are gone.
    """
    try:
        slabs, rows = (sim._slabs, sim._rows) if sim.threads_used > 1 else (None, None)
        if slabs is None:
            raise RuntimeError("thread split: the run uses one thread (no slabs)")
        # two copies: the Verlet passes move the grains, the force kernel must not see it
        pa, moved = sim._pa.copy(), sim._pa.copy()
        hist = tuple(a.copy() for a in (sim._cdt, sim._ct0, sim._cfn, sim._cst))
        T = rows.shape[0] - 1
        calls = {("slab", s): _force_call(sim, slabs[s], slabs[s + 1], pa, hist)
                 for s in range(2 * T)}
        calls.update({("move", c): _verlet_call(sim, rows[c], rows[c + 1], moved) for c in range(T)})
        calls.update({("slab", None): _force_call(sim, 0, 0, pa, hist),
                      ("move", None): _verlet_call(sim, 0, 0, moved)})
    except (AttributeError, ImportError) as err:
        raise RuntimeError(f"thread split needs engine internals that are gone: {err}") from err
    us = call_us(calls, reps)
    call = {"slab": us["slab", None], "move": us["move", None]}
    slab_us = [max(0.0, us["slab", s] - call["slab"]) for s in range(2 * T)]
    move_us = [max(0.0, us["move", c] - call["move"]) for c in range(T)]
    phases = [max(slab_us[2 * c] for c in range(T)),
              max(slab_us[2 * c + 1] + move_us[c] for c in range(T))]
    serial = sum(slab_us) + sum(move_us)
    return {"slabs": slab_us, "moves": move_us, "phases": phases, "step": sum(phases),
            "serial": serial, "speedup": serial / sum(phases), "call": call}


def run_grainflow(data_file, scene=SCENE, warmup=0, steps=100, threads=1, profile=0, timeout=3600):
    """:func:`time_grainflow` in a fresh process with NUMBA_NUM_THREADS = threads."""
    job = {"data_file": os.path.abspath(os.fspath(data_file)), "scene": scene, "warmup": int(warmup),
           "steps": int(steps), "threads": int(threads), "profile": int(profile)}
    return json_run([sys.executable, "-m", "grainflow.bench.harness", json.dumps(job)],
                    thread_env(threads), timeout, "grainflow bench run")


def json_run(cmd, env, timeout, what):
    """Run ``cmd`` (environment ``env``) and return the last line of its output
    that starts with "{", as a dict; RuntimeError naming ``what``, with the
    tail of the output, when it fails or prints none."""
    res = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, env=env)
    rows = [line for line in res.stdout.splitlines() if line.startswith("{")]
    if res.returncode != 0 or not rows:
        tail = "\n".join((res.stdout + res.stderr).strip().splitlines()[-15:])
        raise RuntimeError(f"{what} failed (exit {res.returncode}):\n{tail}")
    return json.loads(rows[-1])


def time_paired(data_file, scene=SCENE, warmup=0, steps=100, threads=(1, 2), rounds=10,
                lammps=True, ideal=True):
    """Time the engine on each thread count, and LAMMPS on one rank, against each
    other in this process: every case set up on the same bed and warmed up,
    then ``rounds`` rounds of one ``steps``-step run of each case, in an order
    that rotates from round to round.  A CPU that changes its speed state
    between processes, or minutes apart, then slows the runs of one round
    alike, and the ratio within a round stays a measure of the engines.

    lammps: also LAMMPS on one rank, when 1 is among the thread counts (its
    module must be importable here, :func:`grainflow.bench.lammps.lammps_env`
    at process start).  ideal: also the ideal static split
    (:class:`grainflow.bench.ideal.IdealSplit`, its step calibrated to the
    engine's on threads[0] times threads[0]) on each thread count that
    divides the largest, when there are two or more.  Returns a dict with
    ``engine = "paired"``, ``n``, ``steps``, ``warmup``, ``rounds``,
    ``threads``, ``threads_used``, ``rates`` (case name -> particle-steps/s
    of each round, the ideal's in particle-steps of the engine's bed; cases
    ``grainflow_T``, ``ideal_T`` and ``lammps_1``), ``ideal_work`` (the
    ideal's line updates a unit; 0: none), and ``ratios`` (name -> the
    per-round ratios: ``threads_T`` grainflow on T threads over grainflow on
    threads[0], ``ideal_T`` the same of the ideal, ``threads_T_of_ideal`` the
    first over the second, ``lammps_1`` grainflow on one thread over LAMMPS
    on one rank).
    """
    if rounds < 1:
        raise ValueError(f"rounds = {rounds}: allowed >= 1")
    threads = [int(t) for t in threads]
    lammps = lammps and 1 in threads
    data = read_lammps_data(data_file)
    n = data.n
    runs = {}
    used = {}
    for t in threads:
        sim = make_simulation(data, scene, threads=t, drive=True)
        sim.run(max(int(warmup), 1))
        runs[f"grainflow_{t}"] = lambda sim=sim: sim.run(int(steps))
        used[t] = int(sim.threads_used)
    from grainflow.dem.spin import INTERPRETED

    ideal_threads = [t for t in threads if max(threads) % t == 0]
    if not ideal or INTERPRETED or threads[0] not in ideal_threads or len(ideal_threads) < 2:
        ideal_threads = []  # (without the JIT: the ideal split times compiled threads)
    work = 0
    if ideal_threads:
        from grainflow.bench.ideal import IdealSplit

        split = IdealSplit(max(threads))
        start = time.perf_counter()
        runs[f"grainflow_{threads[0]}"]()
        work = split.calibrate((time.perf_counter() - start) / int(steps) * threads[0])
        for t in ideal_threads:
            runs[f"ideal_{t}"] = lambda t=t: split.run(t, int(steps))
    lmp = None
    if lammps:
        from grainflow.bench.lammps import open_lammps

        lmp = open_lammps(os.path.abspath(os.fspath(data_file)), scene, int(warmup))
        runs["lammps_1"] = lambda: lmp.command(f"run {int(steps)} pre no post no")
    try:
        rates = alternate_rounds(runs, rounds, n * steps)
    finally:
        if lmp is not None:
            lmp.close()
    base = np.array(rates[f"grainflow_{threads[0]}"])
    ratios = {}
    if lammps:
        ratios["lammps_1"] = (np.array(rates["grainflow_1"]) / np.array(rates["lammps_1"])).tolist()
    for t in threads[1:]:
        ratios[f"threads_{t}"] = (np.array(rates[f"grainflow_{t}"]) / base).tolist()
    for t in ideal_threads[1:]:
        ideal_ratio = np.array(rates[f"ideal_{t}"]) / np.array(rates[f"ideal_{threads[0]}"])
        ratios[f"ideal_{t}"] = ideal_ratio.tolist()
        ratios[f"threads_{t}_of_ideal"] = (np.array(ratios[f"threads_{t}"]) / ideal_ratio).tolist()
    return {"engine": "paired", "n": n, "steps": int(steps), "warmup": int(warmup),
            "rounds": int(rounds), "threads": threads, "threads_used": used, "rates": rates,
            "ideal_work": int(work), "ratios": ratios}


def run_paired(data_file, scene=SCENE, warmup=0, steps=100, threads=(1, 2), rounds=10,
               lammps=True, ideal=True, timeout=3600):
    """:func:`time_paired` in a fresh process with NUMBA_NUM_THREADS = max(threads)
    (and LAMMPS's library path, :func:`grainflow.bench.lammps.lammps_env`)."""
    from grainflow.bench.lammps import lammps_env

    job = {"paired": True, "data_file": os.path.abspath(os.fspath(data_file)), "scene": scene,
           "warmup": int(warmup), "steps": int(steps), "threads": [int(t) for t in threads],
           "rounds": int(rounds), "lammps": bool(lammps), "ideal": bool(ideal)}
    env = thread_env(max(job["threads"]), lammps_env() if lammps else None)
    return json_run([sys.executable, "-m", "grainflow.bench.harness", json.dumps(job)], env,
                    timeout, "paired bench run")


def summarize_paired(result):
    """Per ratio of a :func:`time_paired` result: its median and quartiles over
    the rounds (:func:`grainflow.bench.ab.ratio_rows`, with ``base_threads``: the
    thread count ``threads_T`` ratios are taken against)."""
    return ratio_rows(result, base_threads=result["threads"][0])


def format_paired(rows):
    """:func:`summarize_paired` rows as plain text for people."""
    def threads(t):
        return f"{t} thread{'' if int(t) == 1 else 's'}"

    def label(row):
        kind, t, *of = row["ratio"].split("_")
        base = threads(row["base_threads"])
        if kind == "threads" and of:
            return f"grainflow {threads(t)} / {base} over the ideal split's"
        if kind == "threads":
            return f"grainflow {threads(t)} / grainflow {base}"
        if kind == "ideal":
            return f"ideal split {threads(t)} / {base} (arithmetic in L1)"
        return "grainflow 1 thread / LAMMPS 1 rank"

    return format_ratio_rows("paired in one process", rows, label, 52)


def run_bench(ns=(500, 5000, 20000), threads=(1, 2), steps=None, warmup=None, init=None,
              repeats=1, lammps=True, profile=0, seed=0, log=None, scene="bed", paired=0,
              concurrent=0):
    """Every case: for each N, repeats x (grainflow and LAMMPS, each thread count), alternating.

    ns: bed sizes; threads: thread counts (LAMMPS: MPI ranks when an MPICH
    mpirun exists, else ``-sf omp`` threads); steps, warmup: override the
    protocol; init: one bed file for all (then ns must be its size); repeats:
    alternating repetitions; lammps: also run LAMMPS when it is available
    (its results carry ``ratio``: grainflow / LAMMPS of the run just before);
    profile: steps of the profiled grainflow run (0: none).  ``log``: callable
    receiving each result as it arrives; scene: a name of :data:`SCENES`;
    paired: if > 0, after each N's repeats, one :func:`run_paired` of that
    many rounds (the thread counts, and LAMMPS on one rank, in one process);
    concurrent: if > 0, then one :func:`grainflow.bench.concurrent.run_concurrent`
    of that many rounds (what the machine gives two processes at once).
    Returns (results, lammps_note); each result carries ``scene``.
    """
    name, scene = scene, scene_named(scene)
    from grainflow.bench import lammps as lmp

    if repeats < 1:
        raise ValueError(f"repeats = {repeats}: allowed >= 1")
    if paired < 0:
        raise ValueError(f"paired = {paired}: allowed >= 0 (0: no paired run)")
    if concurrent < 0:
        raise ValueError(f"concurrent = {concurrent}: allowed >= 0 (0: no concurrent run)")
    for t in threads:
        if int(t) < 1:
            raise ValueError(f"threads = {t}: allowed >= 1")
    use_lammps, note = (lmp.lammps_status() if lammps else (False, "LAMMPS not requested (--no-lammps)"))
    mpirun = lmp.mpirun_path() if use_lammps else None
    results = []
    for n in ns:
        path = bed_file(n, init, seed=seed, scene=scene, name=name)
        n_file = read_lammps_data(path).n
        if init is not None and n_file != n:
            raise ValueError(f"--n {n} but the --init bed {path} has {n_file} grains")
        w, s = protocol(n_file, steps, warmup)
        for rep in range(repeats):
            for t in threads:
                r = _with_load(run_grainflow, path, scene, w, s, t, profile=profile if rep == 0 else 0)
                r.update(repeat=rep, bed=path, scene=name)
                results.append(r)
                if log:
                    log(r)
                if use_lammps:
                    gf = r["particle_steps_per_s"]
                    if t == 1 or mpirun is not None:
                        r = _with_load(lmp.run_lammps, path, scene, w, s, ranks=t, omp_threads=1)
                    else:
                        r = _with_load(lmp.run_lammps, path, scene, w, s, ranks=1, omp_threads=t)
                    r.update(repeat=rep, bed=path, scene=name, ratio=gf / r["particle_steps_per_s"])
                    results.append(r)
                    if log:
                        log(r)
        if paired:
            r = _with_load(run_paired, path, scene, w, s, threads, paired, lammps=use_lammps)
            r.update(bed=path, scene=name)
            results.append(r)
            if log:
                log(r)
        if concurrent:
            from grainflow.bench.concurrent import run_concurrent

            r = _with_load(run_concurrent, path, scene, w, s, concurrent)
            r.update(bed=path, scene=name)
            results.append(r)
            if log:
                log(r)
    return results, note


def _with_load(run, *args, **kwargs):
    """``run(*args, **kwargs)``'s result dict with the machine's 1-minute load average
    just before and just after it (``load_before``, ``load_after``): how busy the
    machine was, the run itself included."""
    before = os.getloadavg()[0]
    r = run(*args, **kwargs)
    r.update(load_before=before, load_after=os.getloadavg()[0])
    return r


def summarize(results):
    """Per (n, threads): median and best throughput of each engine, ratios grainflow / LAMMPS.

    Returns a list of dicts with ``n``, ``threads``, ``grainflow`` and ``lammps``
    (median particle-steps/s, None when not run), ``grainflow_best`` and
    ``lammps_best`` (the fastest repeat: on a shared machine the least disturbed
    one), ``*_spread`` ((max - min) / median over the repeats), ``ratio`` (of
    medians), ``ratio_best`` (of bests), ``*_per_cpu_s`` (median particle-steps per
    CPU second) and ``ratio_cpu``, ``*_repeats``, ``*_peak_rss_bytes``, the
    grainflow ``bytes_per_grain``, ``threads_used`` and ``vector_passes``, and ``load`` (the least
    and largest 1-minute load average around the runs of both engines, None
    where the results do not record it).
    """
    results = [r for r in results if r["engine"] in ("grainflow", "lammps")]
    keys = sorted({(r["n"], r["threads"]) for r in results})
    out = []
    for n, t in keys:
        row = {"n": n, "threads": t}
        for eng in ("grainflow", "lammps"):
            vals = [r["particle_steps_per_s"] for r in results
                    if r["engine"] == eng and r["n"] == n and r["threads"] == t]
            med = float(np.median(vals)) if vals else None
            row[eng] = med
            row[f"{eng}_best"] = float(max(vals)) if vals else None
            row[f"{eng}_spread"] = (max(vals) - min(vals)) / med if vals else None
            row[f"{eng}_repeats"] = len(vals)
            rss = [r["peak_rss_bytes"] for r in results
                   if r["engine"] == eng and r["n"] == n and r["threads"] == t]
            row[f"{eng}_peak_rss_bytes"] = max(rss) if rss else None
        gf = [r for r in results if r["engine"] == "grainflow" and r["n"] == n and r["threads"] == t]
        row["bytes_per_grain"] = gf[0]["bytes_per_grain"] if gf else None
        row["threads_used"] = gf[0].get("threads_used", t) if gf else None
        row["vector_passes"] = gf[0].get("vector_passes") if gf else None
        row["ratio"] = row["grainflow"] / row["lammps"] if row["grainflow"] and row["lammps"] else None
        row["ratio_best"] = (row["grainflow_best"] / row["lammps_best"]
                             if row["grainflow_best"] and row["lammps_best"] else None)
        cpu = {eng: [r["particle_steps_per_cpu_s"] for r in results if r["engine"] == eng
                     and r["n"] == n and r["threads"] == t and r.get("particle_steps_per_cpu_s")]
               for eng in ("grainflow", "lammps")}
        for eng, vals in cpu.items():
            row[f"{eng}_per_cpu_s"] = float(np.median(vals)) if vals else None
        row["ratio_cpu"] = (row["grainflow_per_cpu_s"] / row["lammps_per_cpu_s"]
                            if row["grainflow_per_cpu_s"] and row["lammps_per_cpu_s"] else None)
        loads = [r[k] for r in results if r["n"] == n and r["threads"] == t
                 for k in ("load_before", "load_after") if k in r]
        row["load"] = (min(loads), max(loads)) if loads else None
        out.append(row)
    return out


def format_table(summary, note=""):
    """The summary as a plain-text table for people."""
    def num(v, fmt):
        return "-" if v is None else format(v, fmt)

    head = (f"{'N':>6} {'thr':>3} {'grainflow p-steps/s':>20} {'LAMMPS p-steps/s':>17} "
            f"{'ratio':>6} {'best gf':>9} {'best lmp':>9} {'ratio':>6} {'CPU ratio':>9} {'spread gf/lmp':>14} "
            f"{'peak RSS MiB gf/lmp':>20} {'B/grain':>8}")
    lines = [f"{'':>11}{'median of repeats':^46}{'best of repeats':^26}", head, "-" * len(head)]
    for r in summary:
        spread = f"{num(r['grainflow_spread'], '.0%')}/{num(r['lammps_spread'], '.0%')}"
        gf_rss = r["grainflow_peak_rss_bytes"]
        lm_rss = r["lammps_peak_rss_bytes"]
        rss = f"{num(gf_rss and gf_rss / 2**20, '.0f')}/{num(lm_rss and lm_rss / 2**20, '.0f')}"
        used = r.get("threads_used")
        thr = f"{r['threads']}" if used in (None, r["threads"]) else f"{r['threads']}*"
        lines.append(f"{r['n']:>6} {thr:>3} {num(r['grainflow'], '20.3e')} "
                     f"{num(r['lammps'], '17.3e')} {num(r['ratio'], '6.2f')} "
                     f"{num(r['grainflow_best'], '9.2e')} {num(r['lammps_best'], '9.2e')} "
                     f"{num(r['ratio_best'], '6.2f')} {num(r.get('ratio_cpu'), '9.2f')} {spread:>14} "
                     f"{rss:>20} {num(r['bytes_per_grain'], '8.0f')}")
    lines.append("particle-steps/s, all grains counted; spread = (max - min) / median; CPU ratio: of "
                 "particle-steps per CPU second (medians); LAMMPS threads = MPI ranks (or -sf omp "
                 "threads without mpirun)")
    if any(r.get("threads_used") not in (None, r["threads"]) for r in summary):
        lines.append("*: grainflow ran fewer threads than asked, one per EngineSettings.grains_per_thread "
                     "grains (more do not pay on a bed this small)")
    loads = [v for r in summary if r.get("load") for v in r["load"]]
    if loads:
        lines.append(f"machine load (1-minute average, around each run, the runs included): "
                     f"{min(loads):.2f}-{max(loads):.2f}")
    if any(r.get("vector_passes") is False for r in summary):
        lines.append("grainflow: the force kernel's passes ran pair by pair (no AVX-512 on this "
                     "processor, or no JIT): slower than its vector passes, the same results")
    if note:
        lines.append(f"LAMMPS: {note}")
    return "\n".join(lines)


if __name__ == "__main__":
    _job = json.loads(sys.argv[1])
    if _job.get("paired"):
        print(json.dumps(time_paired(_job["data_file"], _job["scene"], _job["warmup"],
                                     _job["steps"], _job["threads"], _job["rounds"],
                                     _job["lammps"], _job["ideal"])), flush=True)
    else:
        print(json.dumps(time_grainflow(_job["data_file"], _job["scene"], _job["warmup"],
                                        _job["steps"], _job["threads"], _job["profile"])),
              flush=True)
