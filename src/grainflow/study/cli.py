"""``grainflow study KNOB`` and ``grainflow study recommend``."""

from grainflow.study.driver import KNOBS


def register(subparsers):
    """Add the ``study`` subcommand (argparse subparsers of grainflow.cli)."""
    p = subparsers.add_parser("study", help="speed-accuracy study of one knob, or the recommendation",
                              description="Measure cost (CPU s, particle-steps) against the error of "
                                          "the observables for one knob; write a tidy CSV, its column "
                                          "description (KNOB.json beside it) and a Pareto plot. "
                                          "'recommend' turns the CSVs into recommended settings.")
    p.add_argument("knob", choices=list(KNOBS) + ["recommend"])
    p.add_argument("--params", help="JSON: {preset, engine, material: {thin, deep}, seed} "
                                    "(knobs) or {preset} (recommend)")
    p.add_argument("--out", required=True, help="output CSV (knob) or JSON (recommend)")
    p.add_argument("--plot", help="output PNG of the Pareto plot (knob)")
    p.add_argument("--inputs", nargs="*", default=[], help="the knobs' CSVs (recommend)")
    p.add_argument("--keep-workdir", action="store_true", help="keep the simulations (debugging)")
    p.add_argument("--workers", type=int, default=1,
                   help="processes for the independent runs of a knob that has them (protocol: its "
                        "ramps); the results do not depend on it (default 1)")
    p.set_defaults(func=_run)


def _run(args):
    if args.knob == "recommend":
        from grainflow.study.recommend import recommend_files

        recommend_files(args.inputs, args.out, args.params)
        return 0
    if not args.params:
        raise ValueError("grainflow study KNOB needs --params JSON")
    from grainflow.study.driver import run_knob

    run_knob(args.knob, args.params, args.out, args.plot, keep_workdir=args.keep_workdir, workers=args.workers)
    return 0
