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
    p.add_argument("--causes", default="",
                   help="the measured causes of disagreements (docs/claim_causes.yaml), named in their why")
    p.add_argument("--references", default="",
                   help="folder of the reference results (reference/PRESET/, grainflow.report.reference): "
                        "their verdicts are shown beside ours, with the cost to conclusive; '' for none")
    p.add_argument("--reference-config", default="{}",
                   help="JSON {preset: config hash} of the current config at each reference's preset "
                        "(a reference made from another config is marked stale)")
    p.add_argument("--out", required=True, help="output report.html")
    p.add_argument("--code", default="", help="hash of the code that drew it (recorded in the output)")
    p.add_argument("--claims", required=True, help="output claims.csv")
    p.set_defaults(func=run)
    r = subparsers.add_parser(
        "reference", help="keep a finished preset's verdicts in the repository",
        description="Write reference/PRESET/: the claims table, fit JSONs, figure PNGs and a summary "
        "(counts by verdict, the run's cost from Snakemake's job records, the commit, every stage's code "
        "hash and the config hash), whole or not at all.",
    )
    r.add_argument("--preset-name", required=True, help="the preset's name (smoke, quick, paper)")
    r.add_argument("--claims", required=True, help="the preset's claims.csv")
    r.add_argument("--fits", nargs="*", default=[], help="fit JSON files")
    r.add_argument("--figures", nargs="*", default=[], help="figure PNG files")
    r.add_argument("--metadata", default=".snakemake/metadata", help="Snakemake's metadata folder (job times)")
    r.add_argument("--results", default="",
                   help="the preset's results folder whose jobs make the cost (default: the folder "
                        "holding --claims' report/ folder, i.e. results/PRESET)")
    r.add_argument("--config-hash", required=True, help="hash of the resolved preset and config")
    r.add_argument("--out", required=True, help="output folder (reference/PRESET)")
    r.add_argument("--stamp", default="", help="also write the summary JSON here (the rule's output)")
    r.set_defaults(func=run_reference)


def run_reference(args):
    """Handler of ``grainflow reference``; returns 0 on success."""
    import json

    from grainflow.io.atomic import write_text
    from grainflow.io.provenance import CODE_OF, git_commit, stage_hash
    from grainflow.report import reference

    import os

    rows = reference.read_claims(args.claims)
    results = args.results or os.path.dirname(os.path.dirname(os.path.normpath(args.claims)))
    cost = reference.cost_summary(reference.snakemake_jobs(args.metadata, results))
    summary = reference.make_summary(args.preset_name, rows, cost, git_commit(),
                                     {stage: stage_hash(stage) for stage in CODE_OF}, args.config_hash)
    reference.write_reference(args.out, args.claims, args.fits, args.figures, summary)
    if args.stamp:
        write_text(args.stamp, json.dumps(summary, indent=1, sort_keys=True) + "\n")
    print(f"reference: {args.out}: {summary['counts']}, {cost['core_hours']:.2f} core-hours", file=sys.stderr)
    return 0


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
                        sensitivity=sensitivity, references=args.references or None, causes=args.causes or None,
                        reference_config=parse_json_object(args.reference_config, "--reference-config"))
    counts = {v: sum(r["verdict"] == v for r in rows) for v in VERDICTS}
    print(f"report: {len(rows)} claims: {counts}; wrote {args.out} and {args.claims}", file=sys.stderr)
    return 0
