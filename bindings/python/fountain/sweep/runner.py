"""Running a sweep on Dask: one task per variant (fountain-engine as its own
process), as many at once on a worker as its cores allow, results as they
complete, then OUT/summary.csv, OUT/summary.json and OUT/contact_sheet.png."""

import csv
import io
import json
import logging
import os
import pathlib
import sys
import time
import uuid

from . import sheet as sheet_mod
from .spec import LEDGER_KEYS, format_value, load
from .variant import VariantFailed, final_record, read_marker, run_variant

# The resource a task asks for: a worker started with --resources cores=N runs
# N // threads_per_run variants at once.
RESOURCE = "cores"


def machine_cores():
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:
        return os.cpu_count() or 1


def local_cluster(workers=None, threads_per_run=1):
    """A LocalCluster sized to this machine: `workers` workers (default: as
    many as cores // threads_per_run), each with an equal share of the cores.
    Workers are threads of this process: the work runs in engine processes,
    and an engine dies with the sweep that started it."""
    from distributed import LocalCluster

    cores = machine_cores()
    n = workers or max(1, cores // threads_per_run)
    share = max(threads_per_run, cores // n)
    # No dashboard, and the scheduler's HTTP endpoints on a free port (not 8787,
    # which another cluster may hold); silence_logs: a failed variant is
    # reported by the sweep, not also as a worker's traceback.
    return LocalCluster(n_workers=n, threads_per_worker=max(1, share // threads_per_run), processes=False,
                        resources={RESOURCE: share}, dashboard_address=None,
                        scheduler_kwargs={"dashboard_address": ":0"}, silence_logs=logging.CRITICAL)


def _resources(client, threads_per_run):
    workers = client.scheduler_info().get("workers", {})
    if workers and all(RESOURCE in (w.get("resources") or {}) for w in workers.values()):
        return {RESOURCE: threads_per_run}
    return None  # workers without the resource: each worker thread runs one variant


class _Progress:
    def __init__(self, total, stream):
        self.total, self.stream, self.done, self.failed = total, stream, 0, 0
        self.tty = hasattr(stream, "isatty") and stream.isatty()
        self.t0 = time.monotonic()

    def update(self, name, ok, wall, error=None):
        self.done += 1
        self.failed += 0 if ok else 1
        elapsed = time.monotonic() - self.t0
        if self.tty:
            width = 30
            filled = width * self.done // max(1, self.total)
            eta = elapsed / self.done * (self.total - self.done)
            self.stream.write(f"\r[{'#' * filled}{'-' * (width - filled)}] {self.done}/{self.total} variants"
                              f"{f', {self.failed} failed' if self.failed else ''} elapsed {elapsed:.0f}s "
                              f"ETA {eta:.0f}s   ")
            if self.done == self.total:
                self.stream.write("\n")
        else:
            state = f"ok in {wall:.1f} s" if ok else f"FAILED: {error}"
            self.stream.write(f"{name} {state} ({self.done}/{self.total})\n")
        self.stream.flush()


def _metric(record, path):
    cur = record
    for key in path.split("."):
        if not isinstance(cur, dict) or key not in cur:
            return None
        cur = cur[key]
    return cur


def _row(s, v, vdir, marker, error):
    row = {"variant": v.name}
    row.update(v.values)
    record = final_record(vdir) if marker is not None else {}
    for m in s.metrics:
        row[m] = _metric(record, m)
    for k in LEDGER_KEYS:
        key = f"ledger.{k}"
        if key not in row:
            row[key] = _metric(record, key)
    attempts = [json.loads(x) for x in _read_lines(vdir / "attempts.jsonl")]
    row["wall_time"] = marker["wall_time"] if marker else sum(a["wall_time"] for a in attempts)
    row["status"] = "ok" if marker is not None else "failed"
    row["error"] = error or ""
    return row


def _read_lines(path):
    try:
        return [s for s in pathlib.Path(path).read_text().splitlines() if s.strip()]
    except OSError:
        return []


def _csv_cell(v):
    if v is None:
        return ""
    if isinstance(v, float):
        return repr(v)
    if isinstance(v, (list, dict, bool)):
        return json.dumps(v)
    return str(v)


def write_summary(out, rows):
    out = pathlib.Path(out)
    sheet_mod.write_atomic(out / "summary.json", json.dumps(rows, indent=1) + "\n")
    buf = io.StringIO()
    columns = list(rows[0]) if rows else []
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(columns)
    for r in rows:
        w.writerow([_csv_cell(r.get(c)) for c in columns])
    sheet_mod.write_atomic(out / "summary.csv", buf.getvalue())


def _contact_sheet(s, out, rows):
    tiles = []
    for v, row in zip(s.variants, rows):
        vdir = out / "variants" / v.name
        image = sheet_mod.preview_frame(vdir, s.sheet["frame"]) if row["status"] == "ok" else None
        lines = v.label() + ([] if row["status"] == "ok" else ["FAILED"])
        tiles.append({"variant": v.name, "lines": lines, "image": image, "failed": row["status"] != "ok"})
    return sheet_mod.make_sheet(out / "contact_sheet.png", tiles, s.sheet["tile"], s.sheet["columns"])


def describe(s, out):
    """The variants as text (for --dry-run)."""
    lines = [f"sweep {s.file}: {len(s.variants)} variants of {s.scene_path} ({s.combine}) -> {out}"]
    for v in s.variants:
        lines.append(f"  {v.name}  " + "  ".join(f"{p}={format_value(x)}" for p, x in v.values.items()))
    return "\n".join(lines)


def run(sweep, client=None, *, out=None, scheduler=None, workers=None, threads_per_run=1, dry_run=False,
        progress=None, base_dir=None):
    """Runs a sweep (a sweep file's path or a dict of the same structure;
    relative paths in a dict start from base_dir, default the current
    folder) and returns its summary rows, one dict per variant. `client`: a
    distributed.Client to run on; else one for `scheduler` (an address);
    else a LocalCluster sized to this machine (or `workers` workers).
    Finished variants of an earlier run into the same `out` are skipped.
    SweepError (file:line:col) for a mistake in the sweep; failed variants
    come back as rows with status 'failed' and their error."""
    s = load(sweep, base_dir=base_dir)
    if out is None:
        stem = pathlib.Path(sweep).stem if not isinstance(sweep, dict) else "sweep"
        out = pathlib.Path("out") / stem
    out = pathlib.Path(out)
    stream = progress if progress is not None else sys.stderr
    if dry_run:
        (progress if progress is not None else sys.stdout).write(describe(s, out) + "\n")
        return []
    (out / "variants").mkdir(parents=True, exist_ok=True)

    todo, markers, errors = [], {}, {}
    for v in s.variants:
        marker = read_marker(out / "variants" / v.name, v.hash)
        if marker is not None:
            markers[v.name] = marker
        else:
            todo.append(v)
    skipped = len(s.variants) - len(todo)

    own_cluster = own_client = None
    if todo:
        from distributed import Client, as_completed

        if client is None:
            if scheduler:
                own_client = client = Client(scheduler, timeout="30s")
            else:
                own_cluster = local_cluster(workers, threads_per_run)
                own_client = client = Client(own_cluster)
        try:
            resources = _resources(client, threads_per_run)
            tasks = [{"name": v.name, "dir": str((out / "variants" / v.name).resolve()), "text": v.text,
                      "hash": v.hash, "threads": threads_per_run, "checkpoint_every": s.checkpoint_every,
                      "timeout": s.timeout} for v in todo]
            token = uuid.uuid4().hex[:8]
            futures = client.map(run_variant, tasks, key=[f"fountain-sweep-{token}-{v.name}" for v in todo],
                                 retries=s.retries, resources=resources, pure=False)
            names = {f.key: v.name for f, v in zip(futures, todo)}
            bar = _Progress(len(todo), stream)
            for f in as_completed(futures):
                name = names[f.key]
                if f.status == "finished":
                    markers[name] = f.result()
                    bar.update(name, True, markers[name]["wall_time"])
                else:
                    e = f.exception()
                    errors[name] = str(e) if isinstance(e, VariantFailed) else f"{type(e).__name__}: {e}"
                    bar.update(name, False, 0.0, errors[name])
        finally:
            if own_client is not None:
                own_client.close()
            if own_cluster is not None:
                own_cluster.close()

    rows = [_row(s, v, out / "variants" / v.name, markers.get(v.name), errors.get(v.name)) for v in s.variants]
    write_summary(out, rows)
    if s.sheet is not None:
        _contact_sheet(s, out, rows)
    failed = [r["variant"] for r in rows if r["status"] != "ok"]
    stream.write(f"sweep: {len(rows)} variants: {len(todo)} run, {skipped} skipped (finished earlier), "
                 f"{len(failed)} failed -> {out}\n")
    stream.flush()
    return rows
