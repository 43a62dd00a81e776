"""``grainflow convert``: rewrite a trajectory in another netCDF form (AMBER netCDF-3 for MDAnalysis)."""

import sys


def register(subparsers):
    """Add the ``convert`` subcommand."""
    from grainflow.io.trajectory import FORMATS

    p = subparsers.add_parser(
        "convert", help="rewrite a trajectory in another netCDF form (amber: for MDAnalysis)",
        description="Rewrite a grainflow trajectory, whole or not at all. 'amber' is the netCDF-3 "
        "64-bit-offset AMBER form, the only one MDAnalysis reads; 'netcdf4' the compressed default "
        "(xarray, OVITO, VMD read both). Files written before the x-only periodic cell get it on the way.",
    )
    p.add_argument("--format", default="amber", choices=sorted(FORMATS), help="target form (default: amber)")
    p.add_argument("src", metavar="IN", help="trajectory to read (.nc)")
    p.add_argument("dst", metavar="OUT", help="file to write (.nc)")
    p.set_defaults(func=run)


def run(args):
    """Handler of ``grainflow convert``; returns 0 on success."""
    from grainflow.io.trajectory import convert_trajectory

    convert_trajectory(args.src, args.dst, format=args.format)
    print(f"convert: {args.src} -> {args.dst} ({args.format})", file=sys.stderr)
    return 0
