"""``grainflow reduce {thin,relax,deep}``: trajectories to reduced netCDF files.

    grainflow reduce thin  --params JSON --traj sim/thin/P{P}_ramp.nc  --out reduced/thin/P{P}_ramp.nc
    grainflow reduce relax --params JSON --traj sim/thin/P40_relax.nc  --out reduced/thin/P40_relax.nc
    grainflow reduce deep  --params JSON --traj sim/deep/{run}.nc      --out reduced/deep/{run}.nc

``--params`` keys: :mod:`grainflow.reduce.params`.
"""

import sys
import time

from grainflow.reduce.deep import reduce_deep
from grainflow.reduce.output import write_dataset
from grainflow.reduce.params import parse_params
from grainflow.reduce.relax import reduce_relaxation
from grainflow.reduce.thin import reduce_thin_ramp

REDUCERS = {
    "thin": (reduce_thin_ramp, "thin Couette ramp: layer averages per ramp step"),
    "relax": (reduce_relaxation, "relaxation after kicks: rho(t), gamma_dot(t) per branch"),
    "deep": (reduce_deep, "deep layer: vertical profiles over the steady window"),
}


def register(subparsers):
    """Add ``reduce`` and its subcommands to the ``grainflow`` parser."""
    parser = subparsers.add_parser("reduce", help="coarse-grain trajectories (xarray/netCDF)",
                                   description=__doc__.split("\n\n")[0])
    sub = parser.add_subparsers(dest="reduce_kind", metavar="KIND", required=True)
    for kind, (_, text) in REDUCERS.items():
        p = sub.add_parser(kind, help=text, description=text)
        p.add_argument("--params", default="{}", help="JSON object of reduction parameters")
        p.add_argument("--traj", required=True, help="input trajectory (.nc)")
        p.add_argument("--out", required=True, help="output reduced file (.nc)")
        p.set_defaults(func=run, reduce_kind=kind)


def run(args):
    """Handler: reduce ``args.traj`` into ``args.out``; returns 0."""
    reducer = REDUCERS[args.reduce_kind][0]
    params = parse_params(args.params)
    t0 = time.perf_counter()
    print(f"grainflow reduce {args.reduce_kind}: {args.traj} -> {args.out} "
          f"with {params.to_dict()}", file=sys.stderr)
    ds = reducer(args.traj, params.to_dict())
    write_dataset(ds, args.out)
    print(f"grainflow reduce {args.reduce_kind}: wrote {args.out} in "
          f"{time.perf_counter() - t0:.1f} s", file=sys.stderr)
    return 0
