"""One variant, run on a Dask worker: fountain-engine as its own process in
OUT/variants/wNNNN/, resumed from its checkpoint when an earlier attempt
died, finished with a marker (done.json) holding the hash of its resolved
scene so that a rerun of the sweep skips it."""

import contextlib
import ctypes
import fcntl
import json
import os
import pathlib
import shutil
import signal
import subprocess
import sys
import time

from .engine import find_engine

MARKER = "done.json"
SCENE = "variant.yaml"
LOG = "log.txt"
ATTEMPTS = "attempts.jsonl"
KEEP = (".lock",)


class VariantFailed(Exception):
    """The engine failed for this variant (its exit status and last words)."""


def read_marker(vdir, digest):
    """The marker of a variant finished with this resolved scene, or None."""
    try:
        marker = json.loads((pathlib.Path(vdir) / MARKER).read_text())
    except (OSError, ValueError):
        return None
    if marker.get("hash") != digest or not (pathlib.Path(vdir) / "stats.jsonl").is_file():
        return None
    return marker


@contextlib.contextmanager
def _locked(vdir):
    # One engine per variant folder, even if the scheduler starts a task
    # again while a worker it gave up on still runs it.
    with open(vdir / ".lock", "w") as f:
        fcntl.flock(f, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(f, fcntl.LOCK_UN)


def _die_with_parent():
    """preexec_fn: the engine gets SIGKILL when the worker that started it
    dies (Linux), so no orphan keeps writing into the variant's folder."""
    parent = os.getppid()
    try:
        ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        return
    if os.getppid() != parent:
        os._exit(1)


def _write_atomic(path, text):
    temp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    temp.write_text(text)
    os.replace(temp, path)


def _clear(vdir):
    for p in vdir.iterdir():
        if p.name in KEEP:
            continue
        if p.is_dir() and not p.is_symlink():
            shutil.rmtree(p)
        else:
            p.unlink()


def _attempts(vdir):
    try:
        return [json.loads(s) for s in (vdir / ATTEMPTS).read_text().splitlines() if s.strip()]
    except (OSError, ValueError):
        return []


def engine_env(threads):
    """The environment of a variant's engine: Mesa's software renderer (the
    previews) held to the run's threads too, unless the user set it."""
    env = dict(os.environ)
    env.setdefault("LP_NUM_THREADS", str(threads))
    return env


def run_variant(task):
    """task: {name, dir, text (variant.yaml), hash, threads, checkpoint_every,
    timeout}. Returns the marker; raises VariantFailed (Dask retries it)."""
    vdir = pathlib.Path(task["dir"])
    vdir.mkdir(parents=True, exist_ok=True)
    with _locked(vdir):
        done = read_marker(vdir, task["hash"])
        if done is not None:
            return done
        scene = vdir / SCENE
        if not scene.is_file() or scene.read_text() != task["text"]:
            _clear(vdir)  # another scene (an edited sweep): start over
            _write_atomic(scene, task["text"])
        checkpoint = vdir / "checkpoint.state"
        resume = checkpoint.is_file()
        cmd = [find_engine(), "--threads", str(task["threads"]), "--checkpoint-every", str(task["checkpoint_every"])]
        if resume:
            cmd += ["--resume", str(checkpoint)]
        cmd += ["--out", str(vdir), str(scene)]
        with open(vdir / LOG, "a") as log:
            log.write(f"== {time.strftime('%Y-%m-%d %H:%M:%S')} on {os.uname().nodename}: "
                      f"{'resumed from checkpoint.state' if resume else 'started'}\n$ {' '.join(cmd)}\n")
            log.flush()
            start = log.tell()
            t0 = time.monotonic()
            proc = subprocess.Popen(cmd, stdin=subprocess.DEVNULL, stdout=log, stderr=subprocess.STDOUT,
                                    env=engine_env(task["threads"]),
                                    preexec_fn=_die_with_parent if sys.platform.startswith("linux") else None)
            timed_out = False
            try:
                rc = proc.wait(timeout=task.get("timeout"))
            except subprocess.TimeoutExpired:
                proc.kill()
                rc = proc.wait()
                timed_out = True
            wall = time.monotonic() - t0
        with open(vdir / ATTEMPTS, "a") as f:
            f.write(json.dumps({"resumed": resume, "wall_time": wall, "returncode": rc, "timed_out": timed_out}) + "\n")
        if timed_out:
            raise VariantFailed(f"timed out after {task['timeout']} s (see {vdir / LOG})")
        if rc != 0:
            with open(vdir / LOG) as log:
                log.seek(start)
                words = [s for s in log.read().splitlines() if s.strip()]
            errors = [s for s in words if "error" in s] or words[-3:]
            how = f"exit status {rc}" if rc > 0 else f"killed by signal {-rc}"
            raise VariantFailed(f"fountain-engine {how}: " + " | ".join(errors[-3:]))
        marker = {"hash": task["hash"], "variant": task["name"],
                  "wall_time": sum(a["wall_time"] for a in _attempts(vdir)),
                  "attempts": len(_attempts(vdir)), "finished": time.strftime("%Y-%m-%dT%H:%M:%S")}
        _write_atomic(vdir / MARKER, json.dumps(marker, indent=1) + "\n")
        return marker


def final_record(vdir):
    """The last record of the variant's stats.jsonl."""
    last = None
    with open(pathlib.Path(vdir) / "stats.jsonl") as f:
        for line in f:
            if line.strip():
                last = line
    return json.loads(last) if last else {}
