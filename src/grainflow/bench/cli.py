"""Command-line step of the benchmark: ``grainflow bench``."""

import json
import sys

from grainflow.io.atomic import write_text


def register(subparsers):
    """Add the ``bench`` subcommand."""
    p = subparsers.add_parser(
        "bench", help="time the engine on the sheared dense bed (and LAMMPS beside it, when installed)",
        description="Particle-steps per second of the engine on the benchmark bed of "
        "shared/bench/README.md (N = 500, 5000, 20000, L_x = 50), for 1 and 2 threads, each in "
        "its own process, and the same configuration through LAMMPS when its Python module "
        "loads; prints the ratio grainflow/LAMMPS and peak memory.")
    p.add_argument("--n", type=int, action="append", help="bed size (repeatable; default 500 5000 20000)")
    p.add_argument("--threads", type=int, action="append", help="thread count (repeatable; default 1 2)")
    p.add_argument("--steps", type=int, help="timed steps (default: 100000, 2000, 1000 for N = 500, 5000, 20000)")
    p.add_argument("--warmup", type=int, help="untimed warm-up steps (default: 10000, 10000, 2500)")
    p.add_argument("--init", help="start from this LAMMPS data file (atom_style sphere, types 1 "
                   "mobile, 2 frozen row, 3 plate) instead of the engine-built bed")
    p.add_argument("--repeats", type=int, default=1, help="alternating repetitions of every case (default 1)")
    p.add_argument("--no-lammps", action="store_true", help="time grainflow only")
    p.add_argument("--paired", type=int, default=0, metavar="ROUNDS",
                   help="also, for each N, time the thread counts and LAMMPS on one rank against "
                   "each other in one process, ROUNDS rounds of alternating runs, and print the "
                   "median per-round ratios: steady where the CPU changes speed between processes "
                   "(default 0: not run)")
    p.add_argument("--concurrent", type=int, default=0, metavar="ROUNDS",
                   help="also, for each N, time separate engine processes: one on one thread "
                   "alone, two on one thread at once, one on two threads, ROUNDS alternating "
                   "rounds, and print the median per-round ratios: the first two give the most "
                   "two threads could gain on this machine (default 0: not run)")
    p.add_argument("--profile", type=int, default=0, metavar="STEPS",
                   help="also profile STEPS further grainflow steps (first repeat) and print where time goes")
    p.add_argument("--scene", default="bed", help="bench scene: bed (default; N = 500, 5000, 20000), "
                   "or the study's own on the bench geometry: thin (thin layer, 500 grains, P = 40, "
                   "V = 1, mu = 0.5, e = 0.92), deep (deep run P10V5, 5000 grains, mu = 0.3, e = 0.82)")
    p.add_argument("--seed", type=int, default=0, help="seed of the engine-built bed (default 0)")
    p.add_argument("--json", action="store_true", help="one JSON object per line instead of the table")
    p.add_argument("--out", help="also write all results as JSON lines to this file")
    p.set_defaults(func=cmd_bench)

    p = subparsers.add_parser(
        "bench-ab", help="time the engine of two source trees against each other in one process",
        description="A/B of an engine change: the grainflow packages of two source trees (the "
        "src folders of two checkouts or git archives) loaded side by side in one process, the "
        "bench scene set up on the same bed in each, then alternating rounds of one run each; "
        "prints the median ratio B/A of the rounds and its quartiles.")
    p.add_argument("src_a", help="source tree A (the reference): a folder holding grainflow/")
    p.add_argument("src_b", help="source tree B (the change)")
    p.add_argument("--init", required=True, help="bed to start from (LAMMPS data file, e.g. "
                   "shared/bench/bed5000_settled.data)")
    p.add_argument("--threads", type=int, default=1, help="engine threads (default 1)")
    p.add_argument("--steps", type=int, default=1000, help="steps of each timed run (default 1000)")
    p.add_argument("--warmup", type=int, default=500, help="untimed steps first (default 500)")
    p.add_argument("--rounds", type=int, default=20, help="rounds of one run each (default 20)")
    p.add_argument("--json", action="store_true", help="print the result as one JSON object")
    p.set_defaults(func=cmd_bench_ab)


def cmd_bench(args):
    """``grainflow bench``: run the cases, print a table (or JSON lines)."""
    from grainflow.bench import harness as bench

    default_n = [500, 5000, 20000] if args.scene == "bed" else [bench.SCENES.get(args.scene, (None, 0))[1]]
    ns = args.n or ([] if args.init else default_n)
    if args.init and not ns:
        from grainflow.bench.lammps_data import read_lammps_data

        ns = [read_lammps_data(args.init).n]
    for n in ns:
        if n < 1:
            raise ValueError(f"--n {n}: allowed >= 1")
    threads = args.threads or [1, 2]
    if args.profile < 0:
        raise ValueError(f"--profile {args.profile}: allowed >= 0")
    if args.paired < 0:
        raise ValueError(f"--paired {args.paired}: allowed >= 0 (0: no paired run)")
    if args.concurrent < 0:
        raise ValueError(f"--concurrent {args.concurrent}: allowed >= 0 (0: no concurrent run)")

    def log(r):
        if r["engine"] == "paired":
            line = (f"paired    n={r['n']} threads={','.join(map(str, r['threads']))} "
                    f"{'and LAMMPS ' if 'lammps_1' in r['rates'] else ''}rounds={r['rounds']} "
                    f"steps={r['steps']}")
        elif r["engine"] == "concurrent":
            line = f"concurrent n={r['n']} rounds={r['rounds']} steps={r['steps']}"
        else:
            line = (f"{r['engine']:9s} n={r['n']} threads={r['threads']} steps={r['steps']} "
                    f"{r['particle_steps_per_s']:.3e} particle-steps/s ({r['seconds']:.2f} s)")
        print(f"bench: {line}", file=sys.stderr, flush=True)
        if args.json:
            print(json.dumps({k: v for k, v in r.items() if k != "profile"}), flush=True)

    try:
        results, note = bench.run_bench(ns, threads, steps=args.steps, warmup=args.warmup,
                                        init=args.init, repeats=args.repeats,
                                        lammps=not args.no_lammps, profile=args.profile,
                                        seed=args.seed, log=log, scene=args.scene,
                                        paired=args.paired, concurrent=args.concurrent)
    except RuntimeError as err:
        if "not settled" in str(err):
            # the dispatcher reports ValueError cleanly; say what to do instead
            raise ValueError(f"{err}; start from a settled bed instead: --init "
                             "shared/bench/bed{N}_settled.data") from err
        raise
    summary = bench.summarize(results)
    if not args.json:
        print(bench.format_table(summary, note))
        paired = [row for r in results if r["engine"] == "paired" for row in bench.summarize_paired(r)]
        if paired:
            print(bench.format_paired(paired))
        from grainflow.bench.concurrent import format_concurrent, summarize_concurrent

        concurrent = [row for r in results if r["engine"] == "concurrent"
                      for row in summarize_concurrent(r)]
        if concurrent:
            print(format_concurrent(concurrent))
        for r in results:
            if r.get("profile"):
                print(f"\nprofile, grainflow n={r['n']} threads={r['threads']} (own time, top functions):")
                for p in r["profile"]:
                    print(f"  {p['share']:6.1%} {p['seconds']:8.3f} s {p['calls']:>8d} calls  {p['name']}")
            if r.get("kernels_us"):
                k = r["kernels_us"]
                print(f"kernels, n={r['n']}, one thread, microseconds per step: step {k['step']:.1f} = "
                      f"forces {k['forces']:.1f} + Verlet pass {k['verlet']:.1f} + "
                      f"pack {k['pack']:.1f} + "
                      f"rebuild {k['rebuild_per_step']:.1f} ({k['rebuild']:.0f} per call, "
                      f"{k['rebuilds_per_1000_steps']:.1f} per 1000 steps) + other {k['other']:.1f}; "
                      f"{k['pairs_per_grain']:.2f} listed pairs and {k['contacts_per_grain']:.2f} "
                      "contacts per grain")
                passes = k.get("force_passes", {})
                if passes:
                    print("force kernel passes, microseconds: "
                          + ", ".join(f"{name} {us:.1f}" for name, us in passes.items()))
            if r.get("thread_split_us"):
                k = r["thread_split_us"]
                print(f"thread split, n={r['n']}, {r['threads']} threads, each share timed alone "
                      f"(less {k['call']['slab']:.1f} and {k['call']['move']:.1f} for calling the "
                      "slab and move kernels), microseconds: slabs "
                      f"{' '.join(f'{us:.1f}' for us in k['slabs'])}; moves "
                      f"{' '.join(f'{us:.1f}' for us in k['moves'])}; phases "
                      f"{' + '.join(f'{us:.1f}' for us in k['phases'])} = {k['step']:.1f} against "
                      f"{k['serial']:.1f} on one thread: at most {k['speedup']:.2f}x before "
                      "the barriers")
    if not any(r["engine"] == "lammps" for r in results):
        print(f"bench: LAMMPS not run: {note}", file=sys.stderr)
    if args.out:
        write_text(args.out, "".join(json.dumps(r) + "\n" for r in results))
    return 0


def cmd_bench_ab(args):
    """``grainflow bench-ab``: one A/B in a fresh process, one line (or JSON)."""
    from grainflow.bench.ab import format_ab, run_ab

    try:
        r = run_ab(args.src_a, args.src_b, args.init, warmup=args.warmup, steps=args.steps,
                   threads=args.threads, rounds=args.rounds)
    except RuntimeError as err:
        print(f"grainflow bench-ab: error: {err}", file=sys.stderr)
        return 1
    print(json.dumps(r) if args.json else format_ab(r))
    return 0
