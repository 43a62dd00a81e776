"""Command-line step of the continuum solve: ``grainflow continuum solve``.

The glue between the files and the solver lives with the fits (it reads a reduced
file and fits D), so that ``grainflow.theory`` stays the formulas and imports no
file handling.
"""

import sys

__all__ = ["register"]


def register(subparsers):
    """Add ``continuum solve`` to the ``grainflow`` command."""
    cont = subparsers.add_parser("continuum", help="continuum solve of the order-parameter model")
    sub = cont.add_subparsers(dest="continuum_command", metavar="STEP")
    solve = sub.add_parser("solve", help="stationary rho(y), u(y) of [GL1] for one deep run, D fitted to MD")
    solve.add_argument("--params", required=True,
                       help="JSON object: run, sigma_yx (number or \"plate\"), D_paper, rho_star, A, "
                            "delta_star, q_exponent, mu_f, modes, dt, tol, max_time, D_bounds, P_e, "
                            "g, nu_min, rho_se_floor, convergence_study")
    solve.add_argument("--reduced", required=True, help="reduced deep file results/{fid}/reduced/deep/{run}.nc")
    solve.add_argument("--out", required=True, help="output results/{fid}/continuum/{run}.nc")
    solve.set_defaults(func=_solve)
    cont.set_defaults(func=lambda args: cont.print_help() or 2)


def _solve(args):
    from grainflow.fit.continuum import solve_deep_run
    from grainflow.fit.io import open_reduced, parse_params, write_netcdf_atomic
    from grainflow.io.provenance import stage_hash
    from grainflow.theory.continuum import ConvergenceError

    params = parse_params(args.params)
    ds = open_reduced(args.reduced)
    try:
        out = solve_deep_run(ds, params, log=lambda msg: print(msg, file=sys.stderr))
    except (ConvergenceError, FloatingPointError) as err:
        raise ValueError(f"{args.reduced}: {err}") from err
    out.attrs["code_hash"] = stage_hash("continuum")
    out.attrs["input"] = str(args.reduced)
    write_netcdf_atomic(args.out, out)
    print(f"continuum solve: wrote {args.out} (D_fit = {out.attrs['D_fit']:.4g}, "
          f"rho_rms_fit = {out.attrs['rho_rms_fit']:.3g})", file=sys.stderr)
    return 0
