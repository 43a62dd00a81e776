"""Reference results: what a finished run of a preset concluded, kept in the repository.

``reference/PRESET/`` is small enough to commit (no trajectories): ``claims.csv``,
the fit JSONs (``fits/``), the figures as PNG (``figures/``) and ``summary.json``
with ``summary.md`` beside it (counts by verdict, the cost of the run, the git
commit, the code hash of every workflow stage and the preset's config hash).
Any report sets a reference's verdicts beside its own; a reference made by other
code or another config is marked stale, naming the stages that changed.
The cost comes from Snakemake's own record of each job's start and end
(``.snakemake/metadata``), so it is the run's measured wall time per job.
"""

import base64
import csv
import json
import math
import os
import re
import shutil
import statistics
from dataclasses import dataclass
from datetime import datetime, timezone
from pathlib import Path

from grainflow.io.atomic import atomic_path
from grainflow.report.claims import VERDICTS

#: the folder of the reference results, relative to the repository root
REFERENCE_ROOT = "reference"
#: presets in order of cost, for the side-by-side tables
PRESET_ORDER = ("smoke", "quick", "paper")
#: rules whose jobs are simulations (their span is the run's simulation wall time)
SIMULATION_RULES = ("warm_numba_cache", "study_knob")


@dataclass(frozen=True)
class Job:
    """One finished Snakemake job: its rule, start and end (epoch seconds), outputs, and the
    cores it held (:func:`job_cores`)."""

    rule: str
    start: float
    end: float
    outputs: tuple
    cores: int = 1

    @property
    def seconds(self):
        return self.end - self.start


#: rules that are no part of a run's cost: the job that reads the records (its own record
#: is the previous reference's, possibly from an earlier run of the preset)
NOT_COUNTED = ("reference",)


def snakemake_jobs(metadata_dir, results):
    """The finished jobs whose outputs lie under ``results`` (e.g. results/paper), from
    Snakemake's metadata folder (one JSON record per output file, its name the
    base64 of the output's path; the outputs of one job share its ``job_hash``),
    less the rules of :data:`NOT_COUNTED`.  A missing folder gives no jobs."""
    by_job = {}
    root = Path(metadata_dir)
    if not root.is_dir():
        return []
    prefix = str(results).rstrip("/") + "/"
    for record in root.iterdir():
        try:
            output = base64.b64decode(record.name.encode("ascii")).decode("utf-8")
            data = json.loads(record.read_text())
        except (ValueError, UnicodeError, OSError):
            continue  # not a record of Snakemake's format
        if not output.startswith(prefix) or data.get("incomplete") or data.get("rule") in NOT_COUNTED:
            continue
        start, end = data.get("starttime"), data.get("endtime")
        if not isinstance(start, (int, float)) or not isinstance(end, (int, float)):
            continue
        # one job's outputs share its job_hash; each output has its own start and end
        entry = by_job.setdefault((data.get("rule", "?"), data.get("job_hash", start)),
                                  [start, end, [], job_cores(data.get("shellcmd"))])
        entry[0], entry[1] = min(entry[0], start), max(entry[1], end)
        entry[2].append(output)
    return sorted((Job(rule, start, end, tuple(sorted(outs)), cores)
                   for (rule, _), (start, end, outs, cores) in by_job.items()), key=lambda j: j.start)


def job_cores(shellcmd):
    """The cores a job held: N of its command's ``--threads N`` or ``--workers N`` (the
    options by which the workflow's rules pass ``{threads}``), else 1 (a rule that passes
    neither has ``threads: 1``)."""
    found = re.search(r"--(?:threads|workers) (\d+)\b", shellcmd or "")
    return int(found.group(1)) if found else 1


def busy_seconds(jobs):
    """Seconds during which at least one of ``jobs`` ran (the union of their intervals): the
    run's wall time without the pauses between separate invocations."""
    total, end = 0.0, -math.inf
    for job in sorted(jobs, key=lambda j: j.start):
        if job.end > end:
            total += job.end - max(job.start, end)
            end = job.end
    return total


def cost_summary(jobs):
    """The cost of a run from its jobs: core-hours (sum of job wall times x the job's cores),
    the wall span from the first start to the last end, the busy wall time (:func:`busy_seconds`, the span without pauses between invocations), the
    span of the simulations alone, and the core-hours per rule."""
    if not jobs:
        return {"jobs": 0, "core_hours": 0.0, "span_hours": 0.0, "busy_hours": 0.0,
                "simulation_span_hours": 0.0, "started": None, "finished": None, "by_rule": {}}
    by_rule = {}
    for job in jobs:
        entry = by_rule.setdefault(job.rule, {"jobs": 0, "core_hours": 0.0})
        entry["jobs"] += 1
        entry["core_hours"] += job.seconds * job.cores / 3600.0
    sims = [j for j in jobs if j.rule.startswith("simulate_") or j.rule in SIMULATION_RULES]
    start, end = min(j.start for j in jobs), max(j.end for j in jobs)
    iso = lambda t: datetime.fromtimestamp(t, timezone.utc).strftime("%Y-%m-%d %H:%M:%S UTC")  # noqa: E731
    return {"jobs": len(jobs), "core_hours": sum(e["core_hours"] for e in by_rule.values()),
            "span_hours": (end - start) / 3600.0, "busy_hours": busy_seconds(jobs) / 3600.0,
            "simulation_span_hours": ((max(j.end for j in sims) - min(j.start for j in sims)) / 3600.0
                                      if sims else 0.0),
            "started": iso(start), "finished": iso(end),
            "by_rule": {k: by_rule[k] for k in sorted(by_rule)}}


def read_claims(path):
    """The rows of a claims.csv as dicts (strings, as written)."""
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def verdict_counts(rows):
    """{verdict: number of rows} for every verdict of VERDICTS."""
    return {v: sum(r["verdict"] == v for r in rows) for v in VERDICTS}


def make_summary(preset, rows, cost, commit, code, config_hash, made=None):
    """The summary.json of a reference: preset name, claim count and counts by verdict, the
    cost (:func:`cost_summary`), the commit, {stage: code hash} and the config hash."""
    return {"preset": preset, "made": made or datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M:%S UTC"),
            "claims": len(rows), "counts": verdict_counts(rows), "cost": cost, "commit": commit,
            "code": dict(sorted(code.items())), "config_hash": config_hash}


def summary_markdown(summary):
    """A short human-readable summary.md of a reference's summary."""
    c, cost = summary["counts"], summary["cost"]
    lines = [f"# Reference results: preset `{summary['preset']}`", "",
             f"Made {summary['made']} from commit `{summary['commit']}`.", "",
             f"{summary['claims']} claims: " + ", ".join(f"{c[v]} {v}" for v in VERDICTS) + ".", "",
             f"Cost: {cost['core_hours']:.2f} core-hours in {cost['jobs']} jobs; wall time with a job "
             f"running {cost['busy_hours']:.2f} h (span {cost['span_hours']:.2f} h, {cost['started']} to "
             f"{cost['finished']}; simulations {cost['simulation_span_hours']:.2f} h).", "",
             "| rule | jobs | core-hours |", "|---|---:|---:|"]
    lines += [f"| {rule} | {e['jobs']} | {e['core_hours']:.3f} |" for rule, e in cost["by_rule"].items()]
    lines += ["", f"Config hash `{summary['config_hash']}`; code hash of each stage:", ""]
    lines += [f"- {stage}: `{h}`" for stage, h in summary["code"].items()]
    return "\n".join(lines) + "\n"


def write_reference(out_dir, claims_csv, fits, figures, summary):
    """Write the reference folder ``out_dir`` whole or not at all: claims.csv, fits/*.json,
    figures/*.png, summary.json and summary.md (built beside it, then swapped in)."""
    out = Path(out_dir)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp, old = out.with_name(out.name + ".tmp"), out.with_name(out.name + ".old")
    for p in (tmp, old):
        shutil.rmtree(p, ignore_errors=True)
    try:
        (tmp / "fits").mkdir(parents=True)
        (tmp / "figures").mkdir()
        shutil.copyfile(claims_csv, tmp / "claims.csv")
        for p in fits:
            shutil.copyfile(p, tmp / "fits" / Path(p).name)
        for p in figures:
            shutil.copyfile(p, tmp / "figures" / Path(p).name)
        (tmp / "summary.json").write_text(json.dumps(summary, indent=1, sort_keys=True) + "\n")
        (tmp / "summary.md").write_text(summary_markdown(summary))
        if out.exists():
            os.replace(out, old)
        os.replace(tmp, out)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
        shutil.rmtree(old, ignore_errors=True)
    return out


@dataclass(frozen=True)
class Reference:
    """A reference read back: preset name, {claim id: row} and its summary."""

    name: str
    rows: dict
    summary: dict

    def stale(self, code, config_hash=None):
        """Stages whose code hash in ``code`` ({stage: hash}) differs from the reference's,
        plus "config" when ``config_hash`` is given and differs; [] when current."""
        ref = self.summary.get("code", {})
        out = [s for s in sorted(code) if ref.get(s) != code[s]]
        if config_hash is not None and self.summary.get("config_hash") != config_hash:
            out.append("config")
        return out


def load_reference(folder):
    """The reference in ``folder`` (claims.csv and summary.json), or None when it has none;
    a folder with one of the two files but not the other is refused (ValueError)."""
    folder = Path(folder)
    claims, summary = folder / "claims.csv", folder / "summary.json"
    if not claims.exists() and not summary.exists():
        return None
    if not (claims.exists() and summary.exists()):
        raise ValueError(f"reference {folder}: needs both claims.csv and summary.json")
    data = json.loads(summary.read_text())
    return Reference(data.get("preset", folder.name), {r["id"]: r for r in read_claims(claims)}, data)


def load_references(root=REFERENCE_ROOT):
    """{preset: Reference} of every reference folder under ``root``, in PRESET_ORDER first."""
    root = Path(root)
    if not root.is_dir():
        return {}
    names = sorted((p.name for p in root.iterdir() if p.is_dir()),
                   key=lambda n: (PRESET_ORDER.index(n) if n in PRESET_ORDER else len(PRESET_ORDER), n))
    out = {}
    for name in names:
        ref = load_reference(root / name)
        if ref is not None:
            out[name] = ref
    return out


def _num(x):
    try:
        v = float(x)
    except (TypeError, ValueError):
        return None
    return None if math.isnan(v) else v  # inf stays: an undetermined uncertainty


def settling_ratio(row):
    """2 se over what the claim's verdict must resolve: the tolerance of an 'equal' claim,
    the distance from the bound of an 'at least' / 'at most' claim.  At or below 1 the
    precision settles the claim; None without a value or an uncertainty."""
    ours, unc, paper = _num(row.get("reproduced")), _num(row.get("uncertainty")), _num(row.get("paper"))
    if ours is None or unc is None or paper is None or not math.isfinite(ours):
        return None
    if math.isinf(unc):
        return math.inf
    kind = row.get("kind") or ("equal" if _num(row.get("tolerance")) is not None else "bound")
    if kind == "equal":
        tol = _num(row.get("tolerance"))
        return 2.0 * unc / tol if tol else None
    margin = abs(ours - paper)
    return 2.0 * unc / margin if margin > 0 else math.inf


def family_of(row):
    """The claim family a row belongs to: its figure, else its section."""
    return row.get("figure") or row.get("section") or "other"


def family_ratios(rows):
    """{family: median settling ratio over the family's rows that have one}."""
    groups = {}
    for r in rows:
        x = settling_ratio(r)
        if x is not None:
            groups.setdefault(family_of(r), []).append(min(x, 1e3))
    return {f: statistics.median(v) for f, v in sorted(groups.items())}
