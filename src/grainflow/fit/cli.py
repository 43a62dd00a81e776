"""Command-line steps of the fits: ``grainflow fit <what> --thin ... --deep ... --out FILE``.

``--thin`` takes the reduced ramp files (one per pressure), ``--deep`` the
reduced deep files (it may be given with no files: the deep constants are then
absent from the output and listed under ``absent``).  ``--params`` is a JSON
object: ``n_boot`` (bootstrap replicates, default 100), ``seed``, and the
fit's own keys (see each module's PARAMS, e.g. ``e_thin``, ``e_deep`` for gnu
and viscosity).
"""

import importlib
import sys

from grainflow.fit.driver import check_params, run_fit
from grainflow.fit.io import parse_params

__all__ = ["register", "FITS"]

#: subcommand -> (output name, module)
FITS = {
    "thresholds": ("thin_thresholds", "grainflow.fit.thresholds"),
    "order-parameter": ("order_parameter", "grainflow.fit.order_parameter"),
    "q-exponents": ("q_exponents", "grainflow.fit.q_exponents"),
    "viscosity": ("viscosity", "grainflow.fit.viscosity"),
    "gnu": ("gnu", "grainflow.fit.gnu"),
    "temperature": ("temperature", "grainflow.fit.temperature"),
    "deep-stress": ("deep_stress", "grainflow.fit.deep_stress"),
}


def register(subparsers):
    """Add ``fit <what>`` subcommands to the ``grainflow`` command."""
    fit = subparsers.add_parser("fit", help="fits of the theory's constants with uncertainties")
    sub = fit.add_subparsers(dest="fit_command", metavar="WHAT")
    for cmd, (name, modname) in FITS.items():
        p = sub.add_parser(cmd, help=f"write fits/{name}.json")
        p.add_argument("--thin", nargs="*", default=[], help="reduced thin ramp files, in order of pressure")
        p.add_argument("--deep", nargs="*", default=[], help="reduced deep files (may be empty)")
        p.add_argument("--params", default=None, help="JSON object of fit options")
        if cmd == "deep-stress":
            p.add_argument("--table", required=True, help="Table 1 (config/table1.tsv)")
        p.add_argument("--out", required=True, help=f"output results/{{fid}}/fits/{name}.json")
        p.set_defaults(func=_handler(name, modname))
    fit.set_defaults(func=lambda args: fit.print_help() or 2)


def _handler(name, modname):
    def run(args):
        module = importlib.import_module(modname)
        params = parse_params(args.params)
        if getattr(args, "table", None):
            params["table"] = args.table
        params = check_params(params, getattr(module, "PARAMS", {}))
        run_fit(name, module.core, args.thin, args.deep, params, module.METHOD, args.out,
                log=lambda msg: print(msg, file=sys.stderr), groups=module.GROUPS,
                steady_deep_only=getattr(module, "STEADY_DEEP_ONLY", False),
                replicas=getattr(module, "REPLICAS", ()))
        return 0
    return run
