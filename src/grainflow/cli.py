"""The ``grainflow`` command: one subcommand per step of the study.

Each subpackage that has command-line steps registers them from its own
``cli.py`` (a ``register(subparsers)`` function), so the rules call
``grainflow <step> ...`` and every step also runs without Snakemake.
"""

import argparse
import importlib
import sys

from grainflow import __version__

#: subpackages whose ``cli.register`` adds subcommands, in help order
COMMAND_MODULES = (
    "grainflow.scenes.cli",
    "grainflow.reduce.cli",
    "grainflow.fit.cli",
    "grainflow.fit.continuum_cli",
    "grainflow.plots.cli",
    "grainflow.report.cli",
    "grainflow.dem.cli",
    "grainflow.bench.cli",
    "grainflow.study.cli",
    "grainflow.io.cli",
)


def build_parser():
    """The argument parser with every registered subcommand."""
    parser = argparse.ArgumentParser(
        prog="grainflow",
        description="Reproduce Volfson, Tsimring & Aranson, PRE 68, 021301 (2003): "
        "2D DEM of sheared granular layers, reductions, fits, continuum solve, report.",
    )
    parser.add_argument("--version", action="version", version=f"grainflow {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in COMMAND_MODULES:
        try:
            module = importlib.import_module(name)
        except ModuleNotFoundError as err:
            if err.name and (name == err.name or name.startswith(err.name + ".")):
                continue  # that part of the package (or the package itself) is not there
            raise
        module.register(sub)
    return parser


def main(argv=None):
    """Entry point of the ``grainflow`` console script."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        return args.func(args) or 0
    except (ValueError, FileNotFoundError) as err:
        print(f"grainflow {args.command}: error: {err}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
