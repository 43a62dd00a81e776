"""``grainflow plot NAME ...``: draw one figure of the paper from reduced, fit,
continuum and trajectory files; writes ``--out`` (PNG) and the PDF beside it."""

import sys

from grainflow.io.jsonarg import parse_json_object


def register(subparsers):
    """Add the ``plot`` subcommand."""
    from grainflow.plots import FIGURES

    p = subparsers.add_parser(
        "plot", help="draw one figure (PNG + PDF)",
        description="Draw one figure from the given files. A figure draws what exists and "
        "says in its notes what is missing.",
    )
    p.add_argument("name", choices=sorted(FIGURES), metavar="NAME", help="figure: " + ", ".join(FIGURES))
    p.add_argument("--reduced", nargs="*", default=[], help="reduced netCDF files (thin ramps, relaxation, deep)")
    p.add_argument("--fits", nargs="*", default=[], help="fit JSON files")
    p.add_argument("--continuum", nargs="*", default=[], help="continuum netCDF files")
    p.add_argument("--trajectories", nargs="*", default=[], help="trajectory netCDF files (geometry snapshots)")
    p.add_argument("--params", default="{}",
                   help='JSON: {"pressures": [...], "relax_pressure": P, "runs": [...], '
                        '"sigma_yx_table1": {run: value}, "preset": str}')
    p.add_argument("--out", required=True, help="output PNG; the PDF is written beside it")
    p.add_argument("--code", default="", help="hash of the code that drew it (recorded in the output)")
    p.set_defaults(func=run)


def parse_params(text):
    """The --params JSON as a dict; ValueError naming the problem otherwise."""
    return parse_json_object(text, "--params")


def run(args):
    """Handler of ``grainflow plot``; returns 0 on success."""
    from grainflow.plots import render

    params = parse_params(args.params)
    expected = {k: params[k] for k in ("pressures", "relax_pressure", "runs", "sigma_yx_table1") if k in params}
    meta = {k: params[k] for k in ("preset",) if k in params}
    if args.code:
        meta["code_hash"] = args.code
    result = render(args.name, args.out, args.reduced, args.fits, args.continuum, args.trajectories,
                    expected=expected, metadata=meta)
    for note in result.notes:
        print(f"plot {args.name}: {note}", file=sys.stderr)
    print(f"plot {args.name}: wrote {args.out} and its PDF", file=sys.stderr)
    return 0
