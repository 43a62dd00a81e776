"""Command-line step of the engine: ``grainflow warm-cache`` (``grainflow bench`` is in
:mod:`grainflow.bench.cli`)."""

import json
import sys
import time

from grainflow.io.atomic import write_text


def register(subparsers):
    """Add the ``warm-cache`` subcommand."""
    w = subparsers.add_parser("warm-cache", help="compile every engine kernel once (Numba cache)",
                              description="Call grainflow.dem.warm_cache(): every Numba kernel is "
                              "compiled once into the on-disk cache, so parallel jobs load it "
                              "instead of compiling into one cache at once.")
    w.add_argument("--out", help="write a JSON record (flags, seconds, cache dir) here")
    w.set_defaults(func=cmd_warm_cache)


def cmd_warm_cache(args):
    """``grainflow warm-cache``: compile the engine's kernels into Numba's cache."""
    import numba

    from grainflow import __version__
    from grainflow._numba import engine_flags
    from grainflow.dem import warm_cache

    start = time.perf_counter()
    info = warm_cache()
    seconds = time.perf_counter() - start
    print(f"warm-cache: kernels compiled or loaded in {seconds:.1f} s", file=sys.stderr)
    if args.out:
        record = {"grainflow": __version__, "seconds": seconds, "flags": engine_flags(),
                  "cache_dir": numba.config.CACHE_DIR or None, "warm_cache": info}
        write_text(args.out, json.dumps(record, indent=1, default=str) + "\n")
    return 0
