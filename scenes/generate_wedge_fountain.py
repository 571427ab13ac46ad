#!/usr/bin/env python3
"""Generate the reference geometry of the wedge-cube fountain (docs/wedge-fountain.md).

Writes, under scenes/meshes/ next to this script:

  column.obj          the column: six wedge-cut cube elements of 0.5 m edge,
                      stacked with alternating offsets, united into ONE closed,
                      welded, manifold surface (the surface module's mesh)
  basin.obj           the basin (floor + rim walls, open on top) and the channel
                      leaving it in +x, whose plan-view outline is the column's
                      side silhouette laid flat; ONE closed manifold solid
  wedge_fountain.json every derived coordinate a scene needs: emitter segments
                      (the top element's middle edges), the water mask polygon,
                      the drain region, the water level, the heightfield grid

Conventions: metres, Z up, basin floor (top of the floor slab) at z = 0, the
column's bounding box centred on the z axis (x = y = 0) standing on the floor.

The meshes are built with manifold3d booleans (differences for the wedges and
the cavities, unions for the stack and for basin + channel), then canonicalised
(boolean results snapped to 1e-6 m -- all design vertices lie on a 0.05 m
grid -- the refined column rounded to 1e-9 m; welded by position, vertices
sorted; triangles rotated and sorted) so the output is byte-identical on every run and machine. Each mesh is
verified before it is written: every undirected edge is used by exactly two
triangles, every directed edge exactly once (consistent orientation), one
connected component, Euler characteristic 2 (genus 0), no degenerate
triangles, positive (outward) volume equal to the analytic value. Any failure
exits with status 1 and writes nothing.

This script is the command line; the package scenes/wedge_fountain/ holds
the dimensions, the solids, the mesh check and OBJ text, and the scene data.

Usage:
  .venv/bin/python scenes/generate_wedge_fountain.py           # (re)write files
  .venv/bin/python scenes/generate_wedge_fountain.py --check   # verify the
      committed files are exactly what the generator produces (exit 1 if not)
  --out DIR   write somewhere else (default: scenes/meshes beside this script)
"""

from __future__ import annotations

import argparse
import hashlib
import os
import sys
import tempfile

from wedge_fountain.dimensions import SNAP
from wedge_fountain.mesh import MeshError, canonical_mesh, obj_text, verify
from wedge_fountain.scene_data import scene_data, to_json
from wedge_fountain.solids import build_basin, build_column, column_volume_expected


# --------------------------------------------------------------------------
def generate():
    """Return {filename: bytes} and the stats, raising MeshError on failure."""
    col = build_column()
    cpos, ctri = canonical_mesh(col)
    cstats = verify("column.obj", cpos, ctri, column_volume_expected())
    bas = build_basin()
    bpos, btri = canonical_mesh(bas, SNAP)
    bstats = verify("basin.obj", bpos, btri)
    expected_b = float(bas.volume())
    if abs(bstats["volume_m3"] - expected_b) > 1e-6:
        raise MeshError(f"basin.obj: volume after rounding {bstats['volume_m3']} "
                        f"differs from the boolean's {expected_b}")
    files = {
        "column.obj": obj_text("Wedge-cube fountain: column of six wedge-cut 0.5 m "
                               "cube elements (one welded surface)", cpos, ctri, cstats),
        "basin.obj": obj_text("Wedge-cube fountain: basin (2.4 m square inner, "
                              "0.35 m deep) and channel (3 m, column silhouette)",
                              bpos, btri, bstats),
    }
    data = scene_data(cstats, bstats)
    files["wedge_fountain.json"] = to_json(data) + "\n"
    return {k: v.encode("utf-8") for k, v in files.items()}, data


def report(data, files):
    for key, label in (("column", "column.obj"), ("basin", "basin.obj")):
        s = data[key]["stats"]
        print(f"{label:10s} {s['vertices']:6d} vertices {s['triangles']:6d} triangles "
              f"{s['edges']:6d} edges  every edge in exactly 2 triangles: yes  "
              f"oriented: yes  components {s['components']}  genus {s['genus']}  "
              f"volume {s['volume_m3']:.6f} m^3  area {s['area_m2']:.4f} m^2  "
              f"max edge {s['max_edge_m']} m  "
              f"{len(files[label])} bytes  sha256 "
              f"{hashlib.sha256(files[label]).hexdigest()[:16]}")
    w = data["water"]
    print(f"water mask polygon: {len(w['mask_polygon'])} vertices, "
          f"{w['area_m2']:.4f} m^2; level {w['level']} m; grid {w['grid']['resolution']}")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default=os.path.join(os.path.dirname(
        os.path.abspath(__file__)), "meshes"))
    ap.add_argument("--check", action="store_true",
                    help="verify the files in --out match the generator's output")
    args = ap.parse_args(argv)
    try:
        files, data = generate()
    except MeshError as e:
        print(f"generate_wedge_fountain.py: error: {e}", file=sys.stderr)
        return 1
    report(data, files)
    if args.check:
        bad = []
        for name, blob in files.items():
            path = os.path.join(args.out, name)
            try:
                with open(path, "rb") as f:
                    if f.read() != blob:
                        bad.append(f"{path}: differs")
            except OSError as e:
                bad.append(f"{path}: {e.strerror}")
        for b in bad:
            print(f"generate_wedge_fountain.py: error: {b} (re-run the generator)",
                  file=sys.stderr)
        return 1 if bad else 0
    os.makedirs(args.out, exist_ok=True)
    written = []
    for name, blob in sorted(files.items()):
        path = os.path.join(args.out, name)
        fd, tmp = tempfile.mkstemp(dir=args.out, prefix="." + name)
        with os.fdopen(fd, "wb") as f:
            f.write(blob)
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
        written.append(path)
    for path in written:
        print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
