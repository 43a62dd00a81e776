"""``grainflow simulate KIND``: the simulation steps of the workflow.

    grainflow simulate thin-prep --scene JSON --threads N --out P40_prep.npz
    grainflow simulate thin-ramp --scene JSON --threads N --prep P40_prep.npz --out P40_ramp.nc
    grainflow simulate relax     --scene JSON --threads N --prep P40_prep.npz --out P40_relax.nc
    grainflow simulate deep-prep --scene JSON --threads N --out P10V5_prep.npz
    grainflow simulate deep      --scene JSON --threads N --prep P10V5_prep.npz --out P10V5.nc

``--scene`` is the resolved scene as JSON text (or the path of a JSON file);
its ``kind`` must match the subcommand.  A rerun after a kill resumes from the
checkpoint kept next to ``--out``.  Progress and logs go to stderr.
"""

import json
import os

from grainflow.scenes.config import KINDS

NEEDS_PREP = ("thin_ramp", "relax", "deep")
HELP = {
    "thin_prep": "compact the thin layer between its plates under P (writes an engine checkpoint .npz)",
    "thin_ramp": "thin Couette ramp of delta = F/(P Lx) up and down (writes a trajectory .nc)",
    "relax": "kick a jammed thin layer held below yield, record rho(t) per kick amplitude (.nc)",
    "deep_prep": "settle the deep layer under gravity and the plate load P_e (engine checkpoint .npz)",
    "deep": "deep layer driven at V or F_t: transient to steady state, production window (.nc)",
}


def register(subparsers):
    """Add ``simulate`` and its per-kind subcommands."""
    sim = subparsers.add_parser("simulate", help="run a DEM scene (preparation, ramp, relaxation, deep layer)",
                                description=__doc__.split("\n\n")[0])
    kinds = sim.add_subparsers(dest="kind", metavar="KIND")
    for kind in KINDS:
        p = kinds.add_parser(kind.replace("_", "-"), help=HELP[kind], description=HELP[kind])
        p.add_argument("--scene", required=True, help="resolved scene: JSON text or a .json file")
        p.add_argument("--threads", type=int, default=1, help="Numba threads (default 1)")
        if kind in NEEDS_PREP:
            p.add_argument("--prep", required=True, help="preparation checkpoint (.npz)")
        p.add_argument("--out", required=True, help="output: .npz for preparations, .nc trajectory otherwise")
        p.set_defaults(func=cmd_simulate, scene_kind=kind)
    sim.set_defaults(func=lambda args: sim.print_help() or 2)


def load_scene_arg(text):
    """The scene dict from ``--scene``: JSON text, or the path of a JSON file."""
    stripped = text.strip()
    if not stripped.startswith("{"):
        if not os.path.isfile(stripped):
            raise FileNotFoundError(f"--scene {text!r} is neither JSON text nor an existing file")
        with open(stripped) as f:
            stripped = f.read()
    try:
        return json.loads(stripped)
    except json.JSONDecodeError as err:
        raise ValueError(f"--scene is not valid JSON: {err}") from err


def cmd_simulate(args):
    """Run one scene to completion (or resume it); returns 0."""
    from grainflow.scenes.run import simulate

    scene = load_scene_arg(args.scene)
    if isinstance(scene, dict) and scene.get("kind") != args.scene_kind:
        raise ValueError(f"scene kind = {scene.get('kind')!r} does not match the subcommand "
                         f"{args.scene_kind.replace('_', '-')!r} (expects kind {args.scene_kind!r})")
    simulate(scene, args.out, threads=args.threads, prep=getattr(args, "prep", None))
    return 0
