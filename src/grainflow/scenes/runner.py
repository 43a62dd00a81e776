"""The resumable run loop shared by every scene.

A protocol (:mod:`grainflow.scenes.protocols`) advances a simulation in small
deterministic units (a settle, one sample interval, one block); after a unit
the runner checkpoints when the protocol has advanced by ``checkpoint_interval``
of simulated time since the last one.  A checkpoint is committed in this order, each piece whole
or not at all:

1. the trajectory's buffered frames (a complete new ``out + ".part"``),
2. the engine checkpoint into the other of two slots ``out + ".ckpt0.npz"`` /
   ``out + ".ckpt1.npz"`` (the slot the last commit names is never overwritten),
3. ``out + ".ckpt.json``: the slot, the number of committed frames, the
   protocol's position and the scene hash -- the commit point.

A killed job (SIGTERM, SIGKILL, node loss) rerun with the same scene resumes
from ``.ckpt.json``: the engine is restored bitwise, the trajectory keeps the
frames committed with that checkpoint and the protocol continues where it
stood, so the final file equals that of an uninterrupted run.  A sidecar whose
scene hash differs from the new scene is discarded (the run starts afresh).
"""

import json
import os
import signal
import sys
import time

from tqdm import tqdm

from grainflow.io.provenance import config_hash
from grainflow.io.trajectory import TrajectoryError

#: suffixes of the files a run keeps next to its output until it completes
SIDECAR = ".ckpt.json"
SLOTS = (".ckpt0.npz", ".ckpt1.npz")


#: fault injection for the kill-and-resume tests: "STAGE:K" kills this process
#: with SIGKILL at STAGE ("flush": frames committed, engine not yet; "commit":
#: after the commit point) of the K-th checkpoint
FAULT_ENV = "GRAINFLOW_FAULT"


def _fault(stage, count):
    spec = os.environ.get(FAULT_ENV, "")
    if spec and spec == f"{stage}:{count}":
        sys.stderr.flush()
        os.kill(os.getpid(), signal.SIGKILL)


def log(msg):
    """One log line on stderr that does not break the progress bar."""
    if sys.stderr.isatty():
        tqdm.write(msg, file=sys.stderr)
    else:
        print(msg, file=sys.stderr)
    sys.stderr.flush()


class Progress:
    """Progress of a run against the steps it will take: a tqdm bar on a terminal; in a log
    file one line every ``interval`` seconds of wall time, "progress: 41.2 % (612k of 1.49M
    steps), <stage>, <rate> steps/s, <eta> left".

    total, initial: engine steps of the whole run and those already done (a resumed run);
    stage: optional callable returning where the protocol stands (e.g. "ramp step 5 of 33").
    """

    def __init__(self, total, initial=0, stage=None, interval=30.0, stream=None, clock=time.monotonic):
        self.total, self.done = int(total), int(initial)
        self.stage = stage
        self.interval = float(interval)
        self.stream = stream or sys.stderr
        self.clock = clock
        self.t0, self.n0 = clock(), self.done
        self.last = self.t0
        self.bar = None
        if self.stream.isatty():
            self.bar = tqdm(total=self.total, initial=self.done, unit="step", file=self.stream,
                            mininterval=1.0, ncols=100, unit_scale=True)

    def update(self, done):
        """The run has now done ``done`` steps in all."""
        step = max(0, int(done) - self.done)
        self.done = int(done)
        if self.bar is not None:
            self.bar.update(step)
            if self.stage:
                self.bar.set_postfix_str(self.stage(), refresh=False)
            return
        now = self.clock()
        if now - self.last >= self.interval:
            self.last = now
            self.stream.write(self.line(now) + "\n")
            self.stream.flush()

    def line(self, now=None):
        """The progress line of a log file."""
        now = self.clock() if now is None else now
        pct = 100.0 * self.done / self.total if self.total else 100.0
        rate = (self.done - self.n0) / max(now - self.t0, 1e-9)
        left = (self.total - self.done) / rate if rate > 0 else float("inf")
        stage = f", {self.stage()}" if self.stage else ""
        eta = f"{left / 60:.1f} min left" if left != float("inf") else "time left unknown"
        return (f"progress: {pct:5.1f} % ({_count(self.done)} of {_count(self.total)} steps){stage}, "
                f"{rate:.0f} steps/s, {eta}")

    def close(self):
        """End the bar; in a log file, write the final progress line."""
        if self.bar is not None:
            self.bar.close()
        else:
            self.stream.write(self.line() + "\n")
            self.stream.flush()


def _count(n):
    """A step count with a k/M suffix: 612k, 1.49M."""
    for scale, suffix in ((1e6, "M"), (1e3, "k")):
        if n >= scale:
            return f"{n / scale:.3g}{suffix}"
    return str(int(n))


def _write_json(path, obj):
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        json.dump(obj, f, sort_keys=True)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def read_sidecar(out, scene):
    """The committed checkpoint record of output ``out`` for this scene, or None."""
    path = out + SIDECAR
    if not os.path.exists(path):
        return None
    try:
        with open(path) as f:
            record = json.load(f)
    except (OSError, json.JSONDecodeError):
        log(f"resume: {path} is unreadable; starting afresh")
        return None
    if record.get("scene_hash") != config_hash(scene):
        log(f"resume: {path} belongs to another scene; starting afresh")
        return None
    if not os.path.exists(record.get("slot", "")):
        log(f"resume: engine checkpoint {record.get('slot')} is missing; starting afresh")
        return None
    return record


def cleanup(out):
    """Remove the checkpoint files of output ``out`` (after it is complete)."""
    for suffix in (SIDECAR, SIDECAR + ".tmp") + SLOTS:
        if os.path.exists(out + suffix):
            os.remove(out + suffix)


class Runner:
    """Drives a protocol to completion with checkpoints, progress bar and logs.

    Args:
        protocol: a :class:`grainflow.scenes.protocols.Protocol`.
        out: output path (trajectory ``.nc`` or preparation ``.npz``).
        checkpoint_interval: simulated time between checkpoints.
    """

    def __init__(self, protocol, out, checkpoint_interval):
        self.protocol = protocol
        self.out = os.fspath(out)
        self.interval = float(checkpoint_interval)
        self.n_checkpoints = 0

    def run(self):
        p = self.protocol
        record = read_sidecar(self.out, p.scene)
        if record is not None:
            try:
                p.resume(record["slot"], record["frames"], record["protocol"])
            except (TrajectoryError, ValueError, KeyError) as err:
                log(f"resume: cannot resume ({err}); starting afresh")
                record = None
        if record is None:
            cleanup(self.out)
            p.start()
            self.last_checkpoint = 0.0
            self.slot = 0
            log(f"start: {p.describe()}")
        else:
            self.last_checkpoint = record["progress"]
            self.slot = 1 - SLOTS.index(record["slot"][len(self.out):])
            log(f"resume: from {record['slot']} at t = {p.sim.time:.4f} "
                f"(step {p.sim.step}, {record['frames']} frames committed)")
        progress = Progress(p.total_steps(), p.steps_done(), stage=getattr(p, "stage", None))
        try:
            while True:
                done = p.advance()
                progress.update(p.steps_done())
                if done:
                    break
                # protocol progress, not sim.time: relaxation branches restart the clock
                if p.steps_done() * p.dt - self.last_checkpoint >= self.interval - 0.5 * p.dt:
                    self.checkpoint()
        finally:
            progress.close()
        p.finish(self.out)
        cleanup(self.out)
        log(f"done: {self.out}")

    def checkpoint(self):
        """Commit frames, engine state and protocol position (in that order)."""
        p = self.protocol
        self.n_checkpoints += 1
        frames = p.writer.flush() if p.writer is not None else 0
        _fault("flush", self.n_checkpoints)
        slot = self.out + SLOTS[self.slot]
        p.sim.checkpoint(slot)
        _write_json(self.out + SIDECAR, {"scene_hash": config_hash(p.scene), "slot": slot,
                                         "frames": frames, "protocol": p.position(),
                                         "time": p.sim.time, "step": p.sim.step,
                                         "progress": p.steps_done() * p.dt})
        self.slot = 1 - self.slot
        self.last_checkpoint = p.steps_done() * p.dt
        _fault("commit", self.n_checkpoints)
        log(f"checkpoint: t = {p.sim.time:.4f}, step {p.sim.step}, {frames} frames -> {slot}")
