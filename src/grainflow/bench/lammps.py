"""Run the benchmark bed through LAMMPS (PyPI package ``lammps``), for the ratio.

The PyPI wheel's ``liblammps.so`` is linked against MPICH's ``libmpi.so.12``.
Debian's ``libmpich12`` ships that library as ``libmpich.so.12`` only, so
:func:`lammps_env` makes a private folder with a ``libmpi.so.12`` symlink to it
(under the grainflow cache dir) and puts it on ``LD_LIBRARY_PATH`` of the
subprocess that imports LAMMPS (the dynamic loader reads that variable only at
process start, hence the subprocess).  Nothing here is needed for the rest of
the package: without LAMMPS, :func:`lammps_status` says why and the bench runs
grainflow alone.

Each LAMMPS measurement runs in its own process (this file run as a script,
without importing the engine), under ``mpirun -np R`` for R MPI ranks or with
``-sf omp -pk omp T`` for T OpenMP threads.  The input mirrors the grainflow
bench scene (see :func:`lammps_commands` for what differs).
"""

from __future__ import annotations

import importlib.util
import json
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time

#: what the wheel's liblammps.so asks the dynamic loader for
MPI_SONAME = "libmpi.so.12"
#: the name Debian's libmpich12 gives the same library
MPICH_SONAME = "libmpich.so.12"
_LIB_DIRS = ("/usr/lib/x86_64-linux-gnu", "/usr/lib/aarch64-linux-gnu", "/usr/lib64",
             "/usr/lib", "/usr/local/lib")


def cache_dir():
    """The grainflow cache folder: $GRAINFLOW_CACHE, else $XDG_CACHE_HOME/grainflow, else ~/.cache/grainflow."""
    base = os.environ.get("GRAINFLOW_CACHE")
    if not base:
        xdg = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
        base = os.path.join(xdg, "grainflow")
    os.makedirs(base, exist_ok=True)
    return base


def _find_library_file(soname):
    """Full path of a shared library by its soname, from ldconfig's cache or the usual folders."""
    try:
        out = subprocess.run(["ldconfig", "-p"], capture_output=True, text=True, timeout=10).stdout
        for line in out.splitlines():
            parts = line.strip().split(" => ")
            if len(parts) == 2 and parts[0].split()[0] == soname and os.path.exists(parts[1]):
                return parts[1]
    except (OSError, subprocess.SubprocessError):
        pass
    for folder in _LIB_DIRS:
        path = os.path.join(folder, soname)
        if os.path.exists(path):
            return path
    return None


def lammps_env(base_env=None):
    """Environment for a process that imports LAMMPS: ``LD_LIBRARY_PATH`` gets an MPI shim if needed.

    When ``libmpi.so.12`` is already resolvable nothing changes.  Otherwise, if
    Debian's ``libmpich.so.12`` exists, a folder ``<cache>/mpi-shim`` holding a
    symlink ``libmpi.so.12 -> libmpich.so.12`` is created (atomically) and
    prepended to ``LD_LIBRARY_PATH``.  Returns a new dict.
    """
    env = dict(os.environ if base_env is None else base_env)
    if _find_library_file(MPI_SONAME) is not None:
        return env
    target = _find_library_file(MPICH_SONAME)
    if target is None:
        return env
    shim = os.path.join(cache_dir(), "mpi-shim")
    os.makedirs(shim, exist_ok=True)
    link = os.path.join(shim, MPI_SONAME)
    if not (os.path.islink(link) and os.readlink(link) == target):
        tmp = f"{link}.{os.getpid()}.tmp"
        if os.path.lexists(tmp):
            os.unlink(tmp)
        os.symlink(target, tmp)
        os.replace(tmp, link)
    old = env.get("LD_LIBRARY_PATH", "")
    env["LD_LIBRARY_PATH"] = shim + (os.pathsep + old if old else "")
    return env


def peak_rss_bytes():
    """RSS high-water mark of this process's address space, in bytes.

    From ``VmHWM`` in /proc/self/status: ``getrusage``'s ``ru_maxrss`` survives
    ``exec`` on Linux, so a child started by a big parent would report the
    parent's peak.  Falls back to ``ru_maxrss`` where /proc is absent.
    """
    try:
        with open("/proc/self/status", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("VmHWM:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024


_STATUS = None


def lammps_status():
    """(available, message): can a subprocess import LAMMPS and create an instance?

    The answer is computed once per process (a probe subprocess, ~1 s).  The
    message is the LAMMPS version when available, else the reason.
    """
    global _STATUS
    if _STATUS is not None:
        return _STATUS
    if importlib.util.find_spec("lammps") is None:
        _STATUS = (False, "Python module 'lammps' not installed (pip install lammps)")
        return _STATUS
    probe = ("from lammps import lammps; l = lammps(cmdargs=['-log', 'none', '-screen', 'none']); "
             "ok = l.has_style('pair', 'gran/hooke/history') and l.has_style('fix', 'rigid'); "
             "print(l.version(), int(ok))")
    try:
        res = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True,
                             timeout=120, env=lammps_env())
    except (OSError, subprocess.SubprocessError) as err:
        _STATUS = (False, f"LAMMPS probe failed to run: {err}")
        return _STATUS
    if res.returncode != 0:
        tail = (res.stderr.strip().splitlines() or ["(no message)"])[-1]
        hint = "" if _find_library_file(MPICH_SONAME) else " (apt-get install libmpich12?)"
        _STATUS = (False, f"LAMMPS does not load: {tail}{hint}")
        return _STATUS
    version, ok = res.stdout.split()[-2:]
    if ok != "1":
        _STATUS = (False, f"LAMMPS {version} lacks pair gran/hooke/history or fix rigid")
        return _STATUS
    _STATUS = (True, f"LAMMPS {version}")
    return _STATUS


def mpirun_path():
    """Path of an MPICH (Hydra) ``mpirun``, or None when there is none.

    Another MPI's launcher would start independent serial copies with the
    MPICH-built LAMMPS, so only a launcher that reports HYDRA is used.
    """
    exe = shutil.which("mpirun") or shutil.which("mpiexec")
    if exe is None:
        return None
    try:
        out = subprocess.run([exe, "--version"], capture_output=True, text=True, timeout=20)
    except (OSError, subprocess.SubprocessError):
        return None
    return exe if "HYDRA" in (out.stdout + out.stderr).upper() else None


def pair_coeffs(material):
    """The ``pair_style gran/hooke/history`` arguments for a grainflow material.

    material: dict with ``k_n``, ``kt_over_kn``, ``gamma_n``, ``mu``.  LAMMPS damps
    with m_eff gamma_n v_n, grainflow with 2 gamma_n m_e v_n, so LAMMPS's
    gamma_n is twice ours; no tangential dashpot; dampflag 0.
    """
    k_n = float(material["k_n"])
    k_t = k_n * float(material["kt_over_kn"])
    return f"{k_n:.10g} {k_t:.10g} {2.0 * float(material['gamma_n']):.10g} 0.0 {float(material['mu']):.10g} 0"


def lammps_commands(data_file, scene, omp=False):
    """LAMMPS input lines for the bench scene, up to (not including) the runs.

    data_file: ``atom_style sphere`` bed (types 1 mobile, 2 frozen bottom row,
    3 top plate).  scene: dict with ``material`` (see :func:`pair_coeffs`),
    ``dt``, ``skin``, ``gravity`` (g along -y), ``P`` (load per unit length on the
    plate), ``V`` (plate x velocity), ``plate_gravity`` (bool: does gravity act
    on the plate grains too).  omp: the input is meant for ``-sf omp``; the
    integrator is then defined with the suffix off, because ``nve/sphere/omp``
    ignores ``disc`` and integrates spheres (I = 0.4 m R^2).

    Equivalences and differences with grainflow:
    - frozen row: type 2 is not integrated and held by ``fix freeze``, so
      ``pair gran`` damps its contacts with m_eff = the mobile grain's mass, as
      grainflow does for a plate that responds to no force (infinite mass);
    - plate: ``fix rigid single`` with x force and all torques off (x velocity
      stays at V, no rotation, y free); load via ``fix addforce`` of -P Lx / N_p
      on each plate grain.  ``pair gran`` then uses the plate's total mass in
      m_eff for plate-grain contacts, as grainflow does by default
      (``EngineSettings.plate_contact_mass = "body"``);
    - LAMMPS lets F_n go attractive at the end of a collision (no clamp);
    - LAMMPS rotates the stored tangential displacement into the current
      tangent plane each step.
    """
    mat = scene["material"]
    Lx_expr = "(xhi-xlo)"
    lines = [
        "units lj",
        "atom_style sphere",
        "dimension 2",
        "boundary p m p",
        "comm_modify vel yes",
        "atom_modify map array",
        f"read_data {data_file}",
        "set type * density/disc 1.2732395447",
        "group mobile type 1",
        "group frozen type 2",
        "group plate type 3",
        f"neighbor {float(scene['skin']):.10g} bin",
        "neigh_modify delay 0 every 1 check yes exclude type 2 2 exclude type 3 3",
        f"pair_style gran/hooke/history {pair_coeffs(mat)}",
        "pair_coeff * *",
        f"timestep {float(scene['dt']):.10g}",
    ]
    if float(scene["gravity"]) > 0.0:
        group = "all" if scene.get("plate_gravity", True) else "mobile"
        lines.append(f"fix grav {group} gravity {float(scene['gravity']):.10g} vector 0 -1 0")
    if omp:
        lines.append("suffix off")
    lines.append("fix integ mobile nve/sphere disc")
    if omp:
        lines.append("suffix on")
    lines.append("fix hold frozen freeze")
    lines += [
        f"variable fload equal -{float(scene['P']):.10g}*{Lx_expr}/count(plate)",
        "fix load plate addforce 0.0 v_fload 0.0",
        "fix body plate rigid single force * off on off torque * off off off",
        "fix twod all enforce2d",
        f"velocity plate set {float(scene['V']):.10g} NULL NULL",
        "thermo 0",
    ]
    return lines


def run_lammps(data_file, scene, warmup, steps, ranks=1, omp_threads=1, trace=None, timeout=3600):
    """Time the bench scene in LAMMPS in a fresh process; returns a result dict.

    data_file: bed to start from; scene: see :func:`lammps_commands`;
    warmup, steps: untimed and timed step counts; ranks: MPI ranks (> 1 needs an
    MPICH mpirun); omp_threads: OpenMP threads with ``-sf omp`` (ranks must be 1).
    The dict has ``engine = "lammps"``, ``n``, ``threads`` (ranks x omp threads),
    ``ranks``, ``omp_threads``, ``steps``, ``seconds`` (wall time of the timed
    run), ``particle_steps_per_s`` (N steps / seconds, all grains counted),
    ``cpu_seconds`` (CPU time of the timed run, summed over ranks) and
    ``particle_steps_per_cpu_s``,
    ``peak_rss_bytes`` (sum over ranks of each process's RSS high-water mark),
    ``version``, and the plate's final x velocity (a check that the drive held).
    trace: optional (samples, every): after the timed run, record the plate's
    mass-centre height and the x force of the grains on it every ``every`` steps,
    as ``trace_plate_y`` and ``trace_plate_fx`` (lists), to compare the physics
    with grainflow's.
    Raises RuntimeError with LAMMPS's last output lines when the run fails.
    """
    ok, msg = lammps_status()
    if not ok:
        raise RuntimeError(f"LAMMPS not available: {msg}")
    ranks, omp_threads = int(ranks), int(omp_threads)
    if ranks < 1 or omp_threads < 1 or (ranks > 1 and omp_threads > 1):
        raise ValueError(f"ranks = {ranks}, omp_threads = {omp_threads}: allowed ranks >= 1 "
                         "and omp_threads >= 1, not both above 1")
    with tempfile.TemporaryDirectory(prefix="lammps-run-", dir=cache_dir()) as out_dir:
        job = {"data_file": os.path.abspath(os.fspath(data_file)), "scene": scene,
               "warmup": int(warmup), "steps": int(steps), "omp_threads": omp_threads,
               "out_dir": out_dir, "trace": list(trace) if trace else None}
        # run this file by path: ``-m grainflow.bench.lammps`` would import the engine
        # package (Numba, LLVM) into the LAMMPS process and inflate its peak RSS
        cmd = [sys.executable, "-c", "import runpy, sys; runpy.run_path(sys.argv[1], run_name='__main__')",
               os.path.abspath(__file__), json.dumps(job)]
        if ranks > 1:
            mpirun = mpirun_path()
            if mpirun is None:
                raise RuntimeError("ranks > 1 needs an MPICH mpirun (apt-get install mpich)")
            cmd = [mpirun, "-np", str(ranks)] + cmd
        env = lammps_env()
        env["OMP_NUM_THREADS"] = str(omp_threads)
        res = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, env=env)
        rows = []
        for name in sorted(os.listdir(out_dir)):
            with open(os.path.join(out_dir, name), encoding="utf-8") as fh:
                rows.append(json.load(fh))
    if res.returncode != 0 or len(rows) != ranks:
        tail = "\n".join((res.stdout + res.stderr).strip().splitlines()[-15:])
        raise RuntimeError(f"LAMMPS run failed (exit {res.returncode}, {len(rows)} of {ranks} "
                           f"ranks reported):\n{tail}")
    if any(r["world_size"] != ranks for r in rows):
        raise RuntimeError(f"mpirun started {rows[0]['world_size']}-rank worlds, not one of {ranks}: "
                           "the launcher does not match LAMMPS's MPI library")
    head = next(r for r in rows if r["rank"] == 0)
    n = head["n"]
    out = {"engine": "lammps", "n": n, "threads": ranks * omp_threads, "ranks": ranks,
           "omp_threads": omp_threads, "steps": head["steps"], "warmup": head["warmup"],
           "seconds": head["seconds"], "particle_steps_per_s": n * head["steps"] / head["seconds"],
           "cpu_seconds": sum(r["cpu_seconds"] for r in rows),
           "peak_rss_bytes": sum(r["peak_rss_bytes"] for r in rows),
           "plate_vx": head["plate_vx"], "version": head["version"]}
    out["particle_steps_per_cpu_s"] = n * head["steps"] / out["cpu_seconds"]
    if trace:
        out["trace_plate_y"], out["trace_plate_fx"] = head["trace_plate_y"], head["trace_plate_fx"]
    return out


def open_lammps(data_file, scene, warmup, omp_threads=1, extra=()):
    """A LAMMPS instance set up on the bench scene (:func:`lammps_commands`), the
    commands ``extra`` given, ``warmup`` steps run and its neighbour lists and
    forces set up, ready for timed ``run N pre no post no`` commands; the
    caller closes it.  Needs the ``lammps`` module importable in this process
    (:func:`lammps_env` at its start)."""
    from lammps import lammps

    args = ["-log", "none", "-screen", "none", "-nocite"]
    omp = omp_threads > 1
    if omp:
        args += ["-sf", "omp", "-pk", "omp", str(omp_threads)]
    lmp = lammps(cmdargs=args)
    try:
        lmp.commands_list(lammps_commands(data_file, scene, omp=omp))
        lmp.commands_list(list(extra))
        if warmup > 0:
            lmp.command(f"run {int(warmup)} post no")
        lmp.command("run 0 post no")  # neighbour lists and forces set up outside the timing
    except Exception:
        lmp.close()
        raise
    return lmp


def _worker(job):
    """Body of the LAMMPS subprocess: set up, warm up, time, write one JSON file per rank."""
    # x force of the grains on the plate (the addforce load is along y; no gravity
    # on the plate unless asked, and then along y too); defined before the first
    # run, as LAMMPS initialises computes there
    extra = (["compute gf_pf plate reduce sum fx", "variable gf_pfx equal c_gf_pf",
              "variable gf_py equal xcm(plate,y)"] if job.get("trace") else [])
    lmp = open_lammps(job["data_file"], job["scene"], job["warmup"], job["omp_threads"], extra)
    try:
        start, cpu0 = time.perf_counter(), time.process_time()
        lmp.command(f"run {job['steps']} pre no post no")
        seconds, cpu = time.perf_counter() - start, time.process_time() - cpu0
        lmp.command("variable gf_pvx equal vcm(plate,x)")
        plate_vx = lmp.extract_variable("gf_pvx")
        trace_y, trace_fx = [], []
        if job.get("trace"):
            samples, every = job["trace"]
            for _ in range(int(samples)):
                lmp.command(f"run {int(every)} pre no post no")
                trace_fx.append(lmp.extract_variable("gf_pfx"))
                trace_y.append(lmp.extract_variable("gf_py"))
        out = {"rank": lmp.extract_setting("world_rank"), "world_size": lmp.extract_setting("world_size"),
               "n": lmp.get_natoms(), "steps": job["steps"], "warmup": job["warmup"],
               "seconds": seconds, "cpu_seconds": cpu, "plate_vx": plate_vx, "version": lmp.version(),
               "peak_rss_bytes": peak_rss_bytes(), "trace_plate_y": trace_y, "trace_plate_fx": trace_fx}
    finally:
        lmp.close()
    # one file per rank: ranks writing to one stdout can interleave their lines
    path = os.path.join(job["out_dir"], f"rank{out['rank']:05d}.json")
    with open(path + ".part", "w", encoding="utf-8") as fh:
        json.dump(out, fh)
    os.replace(path + ".part", path)


if __name__ == "__main__":
    _worker(json.loads(sys.argv[-1]))
