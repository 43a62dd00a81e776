"""Run one scene: validate, pick its protocol, drive it to completion."""

import os

from grainflow.scenes.config import validate_scene
from grainflow.scenes.protocols import PROTOCOLS
from grainflow.scenes.runner import Runner


def simulate(scene, out, threads=1, prep=None):
    """Validate ``scene`` and run it, writing ``out`` (resuming a killed run).

    Args:
        scene: scene dict or JSON text (docs/interfaces.md section 6).
        out: ``.npz`` (preparations: an engine checkpoint) or ``.nc`` (trajectory).
        threads: Numba threads.  prep: preparation checkpoint for ramp, relax, deep.
    Returns ``out``.
    """
    from grainflow._numba import set_threads

    scene = validate_scene(scene)
    kind = scene["kind"]
    out = os.fspath(out)
    want = ".npz" if kind.endswith("_prep") else ".nc"
    if not out.endswith(want):
        raise ValueError(f"--out {out!r}: a {kind} scene writes a {want} file")
    if prep is not None:
        if kind.endswith("_prep"):
            raise ValueError(f"scene kind {kind!r} makes a preparation and takes no --prep")
        if not os.path.isfile(prep):
            raise FileNotFoundError(f"preparation checkpoint {prep} does not exist")
    parent = os.path.dirname(os.path.abspath(out))
    os.makedirs(parent, exist_ok=True)
    set_threads(threads)
    protocol = PROTOCOLS[kind](scene, out, threads=threads, prep=prep)
    Runner(protocol, out, scene["protocol"]["checkpoint_interval"]).run()
    return out
