"""``grainflow report ...``: the claims table and the self-contained HTML report."""

import sys


def register(subparsers):
    """Add the ``report`` subcommand."""
    p = subparsers.add_parser(
        "report", help="claims table and HTML report",
        description="Evaluate every claim of the paper against our fits and files; write the claims CSV and "
        "one self-contained HTML report with the figures embedded.",
    )
    p.add_argument("--figures", nargs="*", default=[], help="figure PNGs (from grainflow plot)")
    p.add_argument("--fits", nargs="*", default=[], help="fit JSON files")
    p.add_argument("--continuum", nargs="*", default=[], help="continuum netCDF files")
    p.add_argument("--reduced", nargs="*", default=[], help="reduced netCDF files")
    p.add_argument("--trajectories", nargs="*", default=[], help="trajectory files (provenance only)")
    p.add_argument("--study", nargs="*", default=[], help="speed-accuracy study CSVs, PNGs and recommendation JSON (optional)")
    p.add_argument("--preset", default="", help="the resolved preset and config as JSON (provenance)")
    p.add_argument("--params", default="{}",
                   help='JSON: {"pressures": [...], "relax_pressure": P, "runs": [...], '
                        '"sigma_yx_table1": {run: -sigma_yx}, "sensitivity": [{run, base, overrides, what}]} '
                        "(the claims follow them; each defaults to the paper's, Table 1 to this checkout's "
                        "config/table1.tsv; sensitivity: the variants shown beside their bases, default none)")
    p.add_argument("--sensitivity-reduced", nargs="*", default=[],
                   help="reduced deep files of the sensitivity set (its variants and their bases)")
    p.add_argument("--sensitivity-continuum", nargs="*", default=[],
                   help="continuum files of the sensitivity set")
    p.add_argument("--lammps", default="", help="LAMMPS reference numbers (docs/lammps_reference.yaml)")
    p.add_argument("--out", required=True, help="output report.html")
    p.add_argument("--code", default="", help="hash of the code that drew it (recorded in the output)")
    p.add_argument("--claims", required=True, help="output claims.csv")
    p.set_defaults(func=run)


def run(args):
    """Handler of ``grainflow report``; returns 0 on success."""
    from grainflow.io.jsonarg import parse_json_object
    from grainflow.report import build_claims, build_report
    from grainflow.report.claims import VERDICTS

    params = parse_json_object(args.params, "--params")
    expected = {k: params[k] for k in ("pressures", "runs") if k in params}
    claims = build_claims(params.get("pressures"), params.get("relax_pressure"), params.get("sigma_yx_table1"),
                          params.get("runs"))
    sensitivity = {"variants": params.get("sensitivity", []), "reduced": args.sensitivity_reduced,
                   "continuum": args.sensitivity_continuum, "lammps": args.lammps or None}
    rows = build_report(args.out, args.claims, args.figures, args.fits, args.continuum, args.reduced,
                        args.trajectories, args.study, args.preset, expected, claims=claims,
                        sensitivity=sensitivity)
    counts = {v: sum(r["verdict"] == v for r in rows) for v in VERDICTS}
    print(f"report: {len(rows)} claims: {counts}; wrote {args.out} and {args.claims}", file=sys.stderr)
    return 0
