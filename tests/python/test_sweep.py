"""fountain.sweep / fountain-sweep: parameter sweeps on Dask (docs/sweeps.md).
A six-variant sweep of the small spray-and-pool scene, run on a LocalCluster
of two workers, on a real scheduler with two worker processes, killed and
rerun; a variant with a bad value; bad sweep files."""

import contextlib
import io
import json
import os
import pathlib
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

from conftest import SCENES, engine_binary

pytest.importorskip("distributed")
import fountain.sweep  # noqa: E402
from fountain.sweep import font, sheet  # noqa: E402
from fountain.sweep.cli import main as sweep_main  # noqa: E402

pytestmark = pytest.mark.skipif(engine_binary() is None, reason="fountain-engine not built")

SWEEP = f"""sweep: 1
scene: {SCENES / 'jet.yaml'}
frames: 12
parameters:
  emitters.jet.rate: [0.1, 0.2, 0.4]
  modules.pool.damping_rate: {{range: [2, 20], count: 2}}
combine: product
metrics: [transitions.spray->pool.mass, modules.spray.particles, ledger.held]
contact_sheet: {{frame: 9, tile: [120, 68]}}
checkpoint_every: 4
"""


def env():
    e = dict(os.environ)
    e["PYTHONPATH"] = str(pathlib.Path(fountain.__file__).resolve().parent.parent)
    e["FOUNTAIN_ENGINE"] = engine_binary()
    return e


def sweep_cmd(path, *args):
    return [sys.executable, "-m", "fountain.sweep", str(path), *args]


def without_wall_time(rows):
    return [{k: v for k, v in r.items() if k != "wall_time"} for r in rows]


def stats_of(out, name):
    return (pathlib.Path(out) / "variants" / name / "stats.jsonl").read_bytes()


def engine_processes(folder):
    """(pid, parent pid) of the live engines (not zombies) writing into `folder`."""
    found = []
    for p in pathlib.Path("/proc").iterdir():
        if p.name.isdigit():
            try:
                cmd = (p / "cmdline").read_bytes().decode(errors="replace")
                stat = (p / "stat").read_text().rsplit(")", 1)[1].split()
            except (OSError, IndexError):
                continue
            if str(folder) in cmd and "fountain-engine" in cmd and stat[0] not in "ZX":
                found.append((int(p.name), int(stat[1])))
    return found


def engines_writing_into(folder):
    return [pid for pid, _ in engine_processes(folder)]


@pytest.fixture(scope="module")
def sweep_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("sweep") / "jet.sweep.yaml"
    path.write_text(SWEEP)
    return path


@pytest.fixture(scope="module")
def reference(sweep_file, tmp_path_factory):
    """The sweep, uninterrupted, on a LocalCluster of two workers given as client=."""
    from distributed import Client, LocalCluster

    out = tmp_path_factory.mktemp("reference")
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=False, dashboard_address=None,
                      scheduler_kwargs={"dashboard_address": ":0"}, resources={"cores": 1}) as cluster, \
            Client(cluster) as client:
        rows = fountain.sweep.run(sweep_file, client=client, out=out, progress=io.StringIO())
    return out, rows


def test_local_cluster_sweep_rows_metrics_and_contact_sheet(reference):
    out, rows = reference
    assert [r["variant"] for r in rows] == [f"w{i:04d}" for i in range(6)]
    assert all(r["status"] == "ok" and r["error"] == "" for r in rows)
    assert {(r["emitters.jet.rate"], r["modules.pool.damping_rate"]) for r in rows} == {
        (a, b) for a in (0.1, 0.2, 0.4) for b in (2.0, 20.0)}
    assert json.loads((out / "summary.json").read_text()) == rows
    csv_lines = (out / "summary.csv").read_text().splitlines()
    assert len(csv_lines) == 7 and csv_lines[0].startswith("variant,emitters.jet.rate,modules.pool.damping_rate,")
    for r in rows:
        vdir = out / "variants" / r["variant"]
        last = json.loads((vdir / "stats.jsonl").read_text().splitlines()[-1])
        assert last["frame"] == 12
        assert r["transitions.spray->pool.mass"] == last["transitions"]["spray->pool"]["mass"]
        assert r["modules.spray.particles"] == last["modules"]["spray"]["particles"]
        for k, v in last["ledger"].items():
            assert r[f"ledger.{k}"] == v
        assert r["wall_time"] > 0
        assert f"rate: {r['emitters.jet.rate']}" in (vdir / "variant.yaml").read_text()
        assert json.loads((vdir / "done.json").read_text())["variant"] == r["variant"]
        assert (vdir / "log.txt").is_file() and (vdir / "preview" / "frame_0009.png").is_file()
    # More water in, more held by the pool: the rows are each variant's own.
    held = {r["emitters.jet.rate"]: r["ledger.held"] for r in rows}
    assert held[0.1] < held[0.2] < held[0.4]

    img = sheet.read_png(out / "contact_sheet.png")
    layout = json.loads((out / "contact_sheet.json").read_text())["tiles"]
    assert len(layout) == 6
    assert img.shape == (2 * 68 + 3 * 2, 3 * 120 + 4 * 2, 3)
    for t, r in zip(layout, rows):
        assert t["variant"] == r["variant"]
        texts = [lab["text"] for lab in t["labels"]]
        assert texts[0] == r["variant"]
        assert f"rate={r['emitters.jet.rate']:g}" in texts and f"damping_rate={r['modules.pool.damping_rate']:g}" in texts
        # The tile shows that variant's frame 9 above its label band ...
        band_top = min(lab["y"] for lab in t["labels"]) - t["y"] - 2
        want = sheet.fit(sheet.read_png(out / "variants" / r["variant"] / "preview" / "frame_0009.png"), (120, 68))
        got = img[t["y"]:t["y"] + 68, t["x"]:t["x"] + 120]
        assert np.array_equal(got[:band_top], want[:band_top])
        # ... and the label's text is burnt in, glyph for glyph.
        for lab in t["labels"]:
            mask = font.text_mask(lab["text"], lab["scale"])
            region = img[lab["y"]:lab["y"] + mask.shape[0], lab["x"]:lab["x"] + mask.shape[1]]
            assert (region[mask] == 255).all() and (region[~mask] < 255).any()


def test_same_sweep_on_a_scheduler_and_two_worker_processes(sweep_file, reference, tmp_path):
    """... with one worker SIGKILLed while it runs a variant that has a
    checkpoint: the variant resumes from it on the other worker."""
    ref_out, ref_rows = reference
    procs = []
    try:
        sched_file = tmp_path / "scheduler.json"
        procs.append(subprocess.Popen([sys.executable, "-m", "dask", "scheduler", "--host", "127.0.0.1", "--port", "0",
                                       "--no-dashboard", "--scheduler-file", str(sched_file)], env=env(),
                                      stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        deadline = time.monotonic() + 60
        while not sched_file.exists() and time.monotonic() < deadline:
            time.sleep(0.1)
        address = json.loads(sched_file.read_text())["address"]
        assert address.startswith("tcp://127.0.0.1:")
        for i in range(2):
            procs.append(subprocess.Popen([sys.executable, "-m", "dask", "worker", address, "--nthreads", "1",
                                           "--resources", "cores=1", "--no-dashboard", "--no-nanny",
                                           "--name", f"w{i}"], env=env(),
                                          stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        from distributed import Client

        with Client(address, timeout="30s") as c:
            c.wait_for_workers(2, timeout=60)
            assert len(c.scheduler_info()["workers"]) == 2
        out = tmp_path / "out"
        err, result = io.StringIO(), {}

        def sweep():  # the command's main, in this process (no second Dask import)
            with contextlib.redirect_stderr(err):
                result["rc"] = sweep_main([str(sweep_file), "--scheduler", address, "--out", str(out)])

        thread = threading.Thread(target=sweep)
        thread.start()
        workers, killed = {p.pid for p in procs[1:]}, None
        deadline = time.monotonic() + 60
        while thread.is_alive() and killed is None and time.monotonic() < deadline:
            for vdir in sorted(out.glob("variants/w*")):
                if (vdir / "checkpoint.state").exists() and not (vdir / "done.json").exists():
                    parents = [ppid for _, ppid in engine_processes(vdir) if ppid in workers]
                    if parents:
                        os.kill(parents[0], signal.SIGKILL)
                        killed = vdir.name
                        break
            time.sleep(0.005)
        thread.join(timeout=120)
        assert not thread.is_alive()
        assert result["rc"] == 0, err.getvalue()
        assert "6 run, 0 skipped" in err.getvalue()
        assert killed is not None, "no worker was caught running a variant with a checkpoint"
        log = (out / "variants" / killed / "log.txt").read_text()
        assert log.count("\n== ") + log.startswith("== ") == 2 and "resumed from checkpoint.state" in log, log
        rows = json.loads((out / "summary.json").read_text())
        assert without_wall_time(rows) == without_wall_time(ref_rows)
        for row in rows:
            assert stats_of(out, row["variant"]) == stats_of(ref_out, row["variant"])
        assert len(json.loads((out / "contact_sheet.json").read_text())["tiles"]) == 6
    finally:
        for p in reversed(procs):
            p.terminate()
        for p in reversed(procs):
            try:
                p.wait(timeout=10)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()


def test_a_bad_value_fails_its_variant_only(tmp_path):
    path = tmp_path / "bad_value.yaml"
    path.write_text(f"sweep: 1\nscene: {SCENES / 'jet.yaml'}\nframes: 6\n"
                    "parameters:\n  modules.pool.damping_rate: [10, -1, 20]\nretries: 1\ncontact_sheet: {tile: [64, 36]}\n")
    out = tmp_path / "out"
    err = io.StringIO()
    with contextlib.redirect_stderr(err):
        rc = sweep_main([str(path), "--out", str(out), "--workers", "2"])
    assert rc == 1
    assert "w0001 failed" in err.getvalue()
    assert "w0000 failed" not in err.getvalue() and "w0002 failed" not in err.getvalue()
    rows = json.loads((out / "summary.json").read_text())
    assert [r["status"] for r in rows] == ["ok", "failed", "ok"]
    assert "modules.pool.damping_rate: -1 is out of range" in rows[1]["error"]
    assert "variant.yaml:" in rows[1]["error"]  # the engine's file:line:col in the resolved scene
    assert rows[1]["ledger.emitted"] is None and rows[0]["ledger.emitted"] > 0
    attempts = (out / "variants" / "w0001" / "attempts.jsonl").read_text().splitlines()
    assert len(attempts) == 2  # tried, retried once, then recorded
    tiles = json.loads((out / "contact_sheet.json").read_text())["tiles"]
    assert tiles[1]["image"] is None and tiles[1]["labels"][-1]["text"] == "FAILED"


def test_a_variant_past_its_timeout_is_killed_and_recorded(tmp_path):
    path = tmp_path / "slow.yaml"
    path.write_text(f"sweep: 1\nscene: {SCENES / 'jet.yaml'}\nframes: 2000\n"
                    "parameters:\n  simulation.seed: [1]\ntimeout: 0.3\nretries: 0\ncontact_sheet: false\n")
    out = tmp_path / "out"
    rows = fountain.sweep.run(path, out=out, workers=1, progress=io.StringIO())
    assert rows[0]["status"] == "failed" and rows[0]["error"].startswith("timed out after 0.3 s")
    assert engines_writing_into(out) == [] and not (out / "variants" / "w0000" / "done.json").exists()
    assert not (out / "contact_sheet.png").exists()


def test_sigkill_the_sweep_after_three_variants_then_rerun(sweep_file, reference, tmp_path):
    ref_out, ref_rows = reference
    out = tmp_path / "out"
    proc = subprocess.Popen(sweep_cmd(sweep_file, "--out", str(out), "--workers", "1"), env=env(),
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 90
    while time.monotonic() < deadline and proc.poll() is None:
        if len(list(out.glob("variants/*/done.json"))) >= 3:
            break
        time.sleep(0.01)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    finished = sorted(p.parent.name for p in out.glob("variants/*/done.json"))
    assert 3 <= len(finished) < 6
    markers = {n: (out / "variants" / n / "done.json").stat().st_mtime_ns for n in finished}
    deadline = time.monotonic() + 10  # SIGKILL takes a moment on a busy machine
    while engines_writing_into(out) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert engines_writing_into(out) == []  # the engines died with the sweep

    r = subprocess.run(sweep_cmd(sweep_file, "--out", str(out), "--workers", "1"), env=env(), capture_output=True,
                       text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert f"{6 - len(finished)} run, {len(finished)} skipped" in r.stderr
    for n in finished:  # not run again
        assert (out / "variants" / n / "done.json").stat().st_mtime_ns == markers[n]
        assert len((out / "variants" / n / "attempts.jsonl").read_text().splitlines()) == 1
    rows = json.loads((out / "summary.json").read_text())
    assert without_wall_time(rows) == without_wall_time(ref_rows)
    for row in rows:  # a variant cut short resumed from its checkpoint to the same bytes
        assert stats_of(out, row["variant"]) == stats_of(ref_out, row["variant"])


BAD = [
    ("unknown key", "parameters:\n  emitters.jet.rate: [0.1]\nframez: 3\n", 5, 1, "unknown key 'framez' (did you mean 'frames'?)"),
    ("unknown module", "parameters:\n  emitters.top.rate: [0.1]\n", 4, 3, "has no 'top' in emitters (it has: jet)"),
    ("unknown scene key", "parameters:\n  modules.pool.dampng: [0.1]\n", 4, 3, "unknown key 'dampng'"),
    ("empty list", "parameters:\n  modules.pool.damping_rate: []\n", 4, 30, "the list of values is empty"),
    ("empty range", "parameters:\n  modules.pool.damping_rate: {range: [0.1, 0.2], count: 0}\n", 4, 57, "range is empty"),
    ("inverted range", "parameters:\n  modules.pool.damping_rate: {range: [0.2, 0.1], count: 3}\n", 4, 38, "is empty"),
    ("bad combine", "parameters:\n  modules.pool.damping_rate: [0.1]\ncombine: cross\n", 5, 10, "combine must be"),
    ("bad metric", "parameters:\n  modules.pool.damping_rate: [0.1]\nmetrics: [ledger.spilled]\n", 5, 11, "the ledger holds"),
    ("zip lengths", "parameters:\n  modules.pool.damping_rate: [0.1, 0.2]\n  simulation.seed: [1]\ncombine: zip\n", 6, 10,
     "needs as many"),
]


@pytest.mark.parametrize("name,body,line,col,message", BAD, ids=[b[0] for b in BAD])
def test_bad_sweep_files_name_line_and_column(tmp_path, name, body, line, col, message):
    path = tmp_path / "bad.yaml"
    path.write_text(f"sweep: 1\nscene: {SCENES / 'jet.yaml'}\n" + body)
    out = tmp_path / "out"
    err = io.StringIO()
    with contextlib.redirect_stderr(err):
        rc = sweep_main([str(path), "--out", str(out)])
    assert rc == 2
    assert err.getvalue().startswith(f"{path}:{line}:{col}: error: "), err.getvalue()
    assert message in err.getvalue()
    assert not out.exists()  # nothing run


def test_bad_sweep_file_exit_status_from_the_command(tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text(f"sweep: 1\nscene: {SCENES / 'jet.yaml'}\nparameters:\n  emitters.jet.rat: [1]\n")
    r = subprocess.run(sweep_cmd(path, "--out", str(tmp_path / "out")), env=env(), capture_output=True, text=True,
                       timeout=60)
    assert r.returncode == 2 and f"{path}:4:3: error:" in r.stderr and "unknown key 'rat'" in r.stderr
    assert not (tmp_path / "out").exists()
    r = subprocess.run(sweep_cmd(path, "--dry-run", "--workers", "0"), env=env(), capture_output=True, text=True)
    assert r.returncode == 64


def test_a_sweep_given_as_a_dict(tmp_path):
    spec = {"sweep": 1, "scene": "jet.yaml", "frames": 4,
            "parameters": {"simulation.seed": [1, 2], "emitters.jet.velocity": [[0.3, 0, 0.5], [0, 0.3, 0.5]]},
            "combine": "zip"}
    s = fountain.sweep.load(spec, base_dir=SCENES)
    assert [v.values for v in s.variants] == [{"simulation.seed": 1, "emitters.jet.velocity": [0.3, 0, 0.5]},
                                              {"simulation.seed": 2, "emitters.jet.velocity": [0, 0.3, 0.5]}]
    assert s.variants[1].scene["emitters"]["jet"]["velocity"] == [0, 0.3, 0.5]
    assert s.variants[0].scene["simulation"]["duration"] == 4 / 20
    assert s.variants[0].hash != s.variants[1].hash
    spec["parameters"]["simulation.sed"] = [1, 2]
    with pytest.raises(fountain.sweep.SweepError) as e:
        fountain.sweep.load(spec, base_dir=SCENES)
    assert str(e.value).startswith("<sweep dict>: error: parameters: 'simulation.sed' is not a key")
