#!/usr/bin/env python3
"""fountain-usd: seconds per frame to write the USD stage of an output folder.

    PYTHONPATH=build/python .venv/bin/python bench/python/bench_usd.py [--out OUT] [--repeat 3]

Without --out it writes a synthetic 240-frame folder (tests/python/shot_fixture.py)
with --drops spray drops and a --film-grid² -vertex film layer per frame, in
the engine's formats. Reports the best of --repeat wall-clock runs of
fountain.usd.write_stage and the time to open the stage and read one frame.
"""

import argparse
import pathlib
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "tests" / "python"))

from pxr import Usd, UsdGeom  # noqa: E402

from fountain import usd  # noqa: E402
from fountain.shot import Shot  # noqa: E402


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--out")
    p.add_argument("--frames", type=int, default=240)
    p.add_argument("--drops", type=int, default=10000)
    p.add_argument("--film-grid", type=int, default=100)
    p.add_argument("--repeat", type=int, default=3)
    a = p.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        out = a.out
        if out is None:
            from shot_fixture import make_output
            out = tmp
            make_output(out, frames=tuple(range(a.frames)), drops=a.drops, film_grid=a.film_grid)
        n = len(Shot(out).frames)
        best = min(_timed(lambda: usd.write_stage(out)) for _ in range(a.repeat))
        t0 = time.perf_counter()
        stage = Usd.Stage.Open(str(pathlib.Path(out) / "fountain.usda"))
        opened = time.perf_counter() - t0
        mid = Shot(out).frames[n // 2]
        t0 = time.perf_counter()
        for prim in stage.Traverse():
            if prim.IsA(UsdGeom.PointBased):
                UsdGeom.PointBased(prim).GetPointsAttr().Get(mid)
        read = time.perf_counter() - t0
        print(f"frames {n}: write {best:.3f} s = {best / n * 1000:.1f} ms/frame; "
              f"open {opened * 1000:.0f} ms; read frame {mid}: {read * 1000:.1f} ms")


def _timed(fn):
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0


if __name__ == "__main__":
    main()
