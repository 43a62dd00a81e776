"""The grainflow dispatcher for one subpackage's commands alone (the fit tests' CLI calls)."""

import argparse


def dispatcher(register):
    """main(argv) -> exit status, for the commands ``register`` adds: 1 on the errors
    the real dispatcher reports as a one-line message (ValueError, FileNotFoundError)."""

    def main(argv):
        parser = argparse.ArgumentParser(prog="grainflow")
        register(parser.add_subparsers(dest="command"))
        args = parser.parse_args(argv)
        try:
            return args.func(args)
        except (ValueError, FileNotFoundError):
            return 1

    return main
