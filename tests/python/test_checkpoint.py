"""fountain-engine --checkpoint-every: a run SIGKILLed at a random frame and
resumed from OUT/checkpoint.state leaves the same bytes as a run that was
never interrupted (stats.jsonl, every frame file, the last checkpoint)."""

import os
import pathlib
import random
import signal
import subprocess
import time

import pytest

from conftest import SCENES, engine_binary

FRAMES = 80  # simulation.duration 4 s at 20 frames/s
ARGS = ["--quiet", "--set", "simulation.duration=4", "--set", "output.preview={size: [160, 90]}",
        "--checkpoint-every", "7"]


def engine(out, *extra):
    return [engine_binary(), *ARGS, *extra, "--out", str(out), str(SCENES / "jet.yaml")]


def files(folder):
    """Relative path -> bytes of every file, leaving out the hidden temporary
    files a killed writer may leave (.NAME.tmp-PID-N, never a final name)."""
    found = {}
    for p in sorted(pathlib.Path(folder).rglob("*")):
        if p.is_file() and not p.name.startswith("."):
            found[str(p.relative_to(folder))] = p.read_bytes()
    return found


def resume_args(out):
    state = pathlib.Path(out) / "checkpoint.state"
    return ["--resume", str(state)] if state.exists() else []


def kill_at_frame(out, frame):
    """Starts (or resumes) the run and SIGKILLs it once preview frame `frame` exists."""
    proc = subprocess.Popen(engine(out, *resume_args(out)), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    target = pathlib.Path(out) / "preview" / f"frame_{frame:04d}.png"
    deadline = time.monotonic() + 60
    while not target.exists() and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.002)
    proc.send_signal(signal.SIGKILL)
    proc.wait()


def kill_when_rewritten(out, frame, *extra):
    """Removes preview frame `frame`, starts a run (engine args `extra`) and
    SIGKILLs it once it has written that frame again."""
    target = pathlib.Path(out) / "preview" / f"frame_{frame:04d}.png"
    target.unlink()
    proc = subprocess.Popen(engine(out, *extra), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 60
    while not target.exists() and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.002)
    proc.send_signal(signal.SIGKILL)
    assert proc.wait() == -signal.SIGKILL, "the run finished before it was killed"


@pytest.mark.skipif(engine_binary() is None, reason="fountain-engine not built")
def test_sigkill_at_a_random_frame_then_resume_is_byte_identical(tmp_path):
    ref = tmp_path / "ref"
    subprocess.run(engine(ref), check=True)
    expected = files(ref)
    assert "stats.jsonl" in expected and "checkpoint.state" in expected
    assert len([k for k in expected if k.startswith("preview/")]) == FRAMES

    seed = int.from_bytes(os.urandom(4), "little")
    rng = random.Random(seed)
    for trial in range(2):
        out = tmp_path / f"killed{trial}"
        # Killed twice: the second kill hits a run that was itself resumed.
        for frame in sorted(rng.sample(range(2, FRAMES - 10), 2)):
            kill_at_frame(out, frame)
        assert not (out / "stats.jsonl").exists(), "the run finished before it was killed"
        subprocess.run(engine(out, *resume_args(out)), check=True)
        got = files(out)
        assert sorted(got) == sorted(expected), f"seed {seed}, trial {trial}"
        for name in expected:
            assert got[name] == expected[name], f"{name} differs (seed {seed}, trial {trial})"


@pytest.mark.skipif(engine_binary() is None, reason="fountain-engine not built")
def test_two_kills_after_the_same_checkpoint_keep_its_records(tmp_path):
    """Killed at frames 66 and 68 (checkpoints at 63 and 70): the resumed run
    that dies before its first checkpoint must leave the records up to 63 on
    disk for the second resume (they were once lost in a write buffer)."""
    ref = tmp_path / "ref"
    subprocess.run(engine(ref), check=True)
    out = tmp_path / "killed"
    for frame in (66, 68):
        kill_at_frame(out, frame)
    subprocess.run(engine(out, *resume_args(out)), check=True)
    assert (out / "stats.jsonl").read_bytes() == (ref / "stats.jsonl").read_bytes()
    assert not (out / ".stats.jsonl.part.tmp").exists()


@pytest.mark.skipif(engine_binary() is None, reason="fountain-engine not built")
def test_a_fresh_run_supersedes_an_older_checkpoint(tmp_path):
    """A run started afresh (no --resume) in a folder that holds an older
    run's checkpoint.state starts stats.jsonl.part again; killed before its
    own first checkpoint (frame 7), it must not leave the older checkpoint
    (frame 28) to be resumed from with the records after the kill missing."""
    ref = tmp_path / "ref"
    subprocess.run(engine(ref), check=True)
    out = tmp_path / "out"
    kill_at_frame(out, 30)
    assert (out / "checkpoint.state").exists()
    kill_when_rewritten(out, 3)  # afresh
    subprocess.run(engine(out, *resume_args(out)), check=True)
    assert (out / "stats.jsonl").read_bytes() == (ref / "stats.jsonl").read_bytes()


@pytest.mark.skipif(engine_binary() is None, reason="fountain-engine not built")
def test_a_resumed_run_supersedes_a_newer_checkpoint(tmp_path):
    """A run resumed from a state at frame 14 in a folder whose checkpoint.state
    is at frame 28 keeps only the records up to 14; killed before its own
    first checkpoint (frame 21), it must not leave the frame-28 checkpoint
    to be resumed from with the records 15-28 missing."""
    ref = tmp_path / "ref"
    subprocess.run(engine(ref), check=True)
    s14 = tmp_path / "s14.state"
    subprocess.run(engine(tmp_path / "early", "--frames", "14", "--save-state", str(s14)), check=True)
    out = tmp_path / "out"
    kill_at_frame(out, 30)
    assert (out / "checkpoint.state").exists()
    kill_when_rewritten(out, 16, "--resume", str(s14))
    subprocess.run(engine(out, *resume_args(out)), check=True)
    assert (out / "stats.jsonl").read_bytes() == (ref / "stats.jsonl").read_bytes()
    assert files(out) == files(ref)
