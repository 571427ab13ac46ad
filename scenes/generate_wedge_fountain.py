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

Usage:
  .venv/bin/python scenes/generate_wedge_fountain.py           # (re)write files
  .venv/bin/python scenes/generate_wedge_fountain.py --check   # verify the
      committed files are exactly what the generator produces (exit 1 if not)
  --out DIR   write somewhere else (default: scenes/meshes beside this script)
"""

from __future__ import annotations

import argparse
import hashlib
import json
import math
import os
import sys
import tempfile

import numpy as np

try:
    import manifold3d as mf
except ImportError:  # pragma: no cover - message for a fresh checkout
    sys.exit("generate_wedge_fountain.py: needs manifold3d "
             "(listed in requirements-dev.txt; pip install manifold3d)")

# --------------------------------------------------------------------------
# Dimensions (metres). Documented in docs/wedge-fountain.md; change them here.
# --------------------------------------------------------------------------
EDGE = 0.5                 # cube element edge
HALF = EDGE / 2
N_ELEMENTS = 6             # column height 3.0 m
# Alternating sideways (y) offset of element i (0 = bottom): +0.05, -0.05,
# ... so each element steps 0.10 m against the one below; the column's
# bounding box is y in [-0.30, 0.30], centred on the origin.  The offset is
# along the notches (y), so the notched faces +-x stay flush from element to
# element and a film runs down them through every notch; the steps (ledges
# and overhangs) are on the +-y sides.  (An x offset would put a horizontal
# ledge under every notched face, and a film of non-interacting particles
# comes to rest on a level ledge.)
OFFSET_STEP = 0.05
# Two wedges per element, cut as V-notches through the full depth (along y)
# into opposite faces, offset in height against each other.  Each notch has a
# 0.30 m opening on the face and is 0.15 m deep, so its flanks slope at 45
# degrees and its apex ("middle edge") lies at x = +-0.10, in the middle
# third of the element's height.  (Shallower flanks make a film crawl: on a
# 22 degree flank a film is 2.7 times slower than on the vertical face.)
NOTCH_OPEN = 0.30
NOTCH_DEPTH = 0.15
UPPER_NOTCH_Z = (0.15, 0.45)   # on the +x face, element-local z range
LOWER_NOTCH_Z = (0.05, 0.35)   # on the -x face

# Basin: rectangular, inner 2.4 m x 2.4 m, centred on the column.
BASIN_INNER_HALF = 1.2
WALL = 0.10                # wall thickness (basin rim and channel walls)
FLOOR = 0.10               # floor slab thickness (underside at z = -FLOOR)
RIM_HEIGHT = 0.35          # wall top above the floor (basin depth)
WATER_LEVEL = 0.25         # still-water height above the floor
# Channel: leaves the basin in +x; starts at the basin's outer wall face.
# Channel coordinate s (0..3 m along +x) corresponds to column height z.
CHANNEL_X0 = BASIN_INNER_HALF + WALL
CHANNEL_LENGTH = N_ELEMENTS * EDGE
DRAIN_LENGTH = 0.25        # drain region: the last 0.25 m of the channel
OPENING_OVERLAP = 0.05     # opening through the basin wall overlaps both sides
# Surface mesh refinement: the column's triangles are split so their edges are
# roughly this long (manifold3d refine_to_length; the longest comes out at
# 0.175 m), so an 8x8 wet map per triangle has texels of about 1-2 cm.
COLUMN_MAX_EDGE = 0.10
# Heightfield grid over basin + channel (2 cm cells).
GRID_CELL = 0.02
GRID_MARGIN = 0.05

ROUND = 9                  # decimals written to OBJ (1 nanometre)
SNAP = 6                   # decimals boolean results are snapped to (1 micrometre)


def element_offset(i: int) -> float:
    """Sideways (y) offset of element i."""
    return OFFSET_STEP if i % 2 == 0 else -OFFSET_STEP


# --------------------------------------------------------------------------
# Small helpers
# --------------------------------------------------------------------------
def ccw(points):
    """Return the polygon counter-clockwise (positive area)."""
    pts = [tuple(map(float, p)) for p in points]
    area = 0.0
    for (x0, y0), (x1, y1) in zip(pts, pts[1:] + pts[:1]):
        area += x0 * y1 - x1 * y0
    return pts if area > 0 else pts[::-1]


def prism_y(profile_xz, y0: float, y1: float) -> mf.Manifold:
    """Extrude a polygon given in the (x, z) plane along y from y0 to y1."""
    cs = mf.CrossSection([ccw(profile_xz)])
    solid = mf.Manifold.extrude(cs, y1 - y0)       # (u, v, w), w in [0, L]
    # rotate +90 deg about x: (u, v, w) -> (u, -w, v); then shift to y1..y0
    solid = solid.rotate((90.0, 0.0, 0.0))
    return solid.translate((0.0, y1, 0.0))


def box(x0, x1, y0, y1, z0, z1) -> mf.Manifold:
    return mf.Manifold.cube((x1 - x0, y1 - y0, z1 - z0)).translate((x0, y0, z0))


def prism_z(polygon_xy, z0: float, z1: float) -> mf.Manifold:
    cs = polygon_xy if isinstance(polygon_xy, mf.CrossSection) \
        else mf.CrossSection([ccw(polygon_xy)])
    return mf.Manifold.extrude(cs, z1 - z0).translate((0.0, 0.0, z0))


# --------------------------------------------------------------------------
# The column
# --------------------------------------------------------------------------
def wedge_profile(side: int, z_lo: float, z_hi: float, ext: float = 0.1):
    """Triangle (x, z) of a V-notch into the face x = side*HALF (element-local,
    centred at x = 0), apex at depth NOTCH_DEPTH, extended `ext` beyond the
    face so the cut is clean (no coplanar faces)."""
    apex_x = side * (HALF - NOTCH_DEPTH)
    apex_z = 0.5 * (z_lo + z_hi)
    face_x = side * HALF
    out_x = side * (HALF + ext)
    # the notch flanks are the lines apex -> (face_x, z_lo) and apex -> (face_x, z_hi)
    t = (out_x - apex_x) / (face_x - apex_x)
    return [(apex_x, apex_z),
            (out_x, apex_z + t * (z_lo - apex_z)),
            (out_x, apex_z + t * (z_hi - apex_z))]


def element_local() -> mf.Manifold:
    """One cube element, x,y in [-0.25, 0.25], z in [0, 0.5], minus its two
    wedges (cube minus two triangular prisms, through the full depth)."""
    cube = box(-HALF, HALF, -HALF, HALF, 0.0, EDGE)
    w_up = prism_y(wedge_profile(+1, *UPPER_NOTCH_Z), -HALF - 0.1, HALF + 0.1)
    w_lo = prism_y(wedge_profile(-1, *LOWER_NOTCH_Z), -HALF - 0.1, HALF + 0.1)
    return mf.Manifold.batch_boolean([cube, w_up, w_lo], mf.OpType.Subtract)


def element_profile_xz(i: int):
    """Side silhouette (x, z) of element i in world coordinates (CCW), seen
    along y (the offsets are along y, so they do not show in it)."""
    o, z = 0.0, i * EDGE
    a = HALF
    (u0, u1), (l0, l1) = UPPER_NOTCH_Z, LOWER_NOTCH_Z
    ua = 0.5 * (u0 + u1)
    la = 0.5 * (l0 + l1)
    pts = [(-a, 0.0), (a, 0.0), (a, u0), (a - NOTCH_DEPTH, ua), (a, u1),
           (a, EDGE), (-a, EDGE), (-a, l1), (-a + NOTCH_DEPTH, la), (-a, l0)]
    return [(o + x, z + zz) for x, zz in pts]


def build_column() -> mf.Manifold:
    elem = element_local()
    parts = [elem.translate((0.0, element_offset(i), i * EDGE))
             for i in range(N_ELEMENTS)]
    column = mf.Manifold.batch_boolean(parts, mf.OpType.Add)
    # manifold3d's boolean vertices carry ~1e-8 m of float noise; every vertex
    # of the union lies on the 0.05 m design grid, so snap them (1e-6 m) before
    # refining: the refined vertices then stay exactly in their faces' planes
    pos, tri = canonical_mesh(column, SNAP)
    snapped = mf.Manifold(mf.Mesh64(np.ascontiguousarray(pos),
                                    np.ascontiguousarray(tri, dtype=np.uint64)))
    return snapped.refine_to_length(COLUMN_MAX_EDGE)


def column_volume_expected() -> float:
    notch_area = 0.5 * NOTCH_OPEN * NOTCH_DEPTH
    return N_ELEMENTS * (EDGE ** 3 - 2 * notch_area * EDGE)


# --------------------------------------------------------------------------
# Basin and channel
# --------------------------------------------------------------------------
def channel_polygon() -> mf.CrossSection:
    """Channel water region in plan view: the column's side silhouette (x, z)
    laid flat, column height z -> channel x = CHANNEL_X0 + z, column x ->
    channel y.  Union of the six element silhouettes."""
    polys = []
    for i in range(N_ELEMENTS):
        polys.append(ccw([(CHANNEL_X0 + z, x) for x, z in element_profile_xz(i)]))
    return mf.CrossSection.batch_boolean(
        [mf.CrossSection([p]) for p in polys], mf.OpType.Add)


def opening_rect():
    """Passage through the basin's +x wall, as wide as the channel's start
    (element 0 at z < 0.05 has the full cube width)."""
    o = 0.0
    x0 = BASIN_INNER_HALF - OPENING_OVERLAP
    x1 = CHANNEL_X0 + OPENING_OVERLAP
    return [(x0, o - HALF), (x1, o - HALF), (x1, o + HALF), (x0, o + HALF)]


def basin_rect():
    b = BASIN_INNER_HALF
    return [(-b, -b), (b, -b), (b, b), (-b, b)]


def water_region() -> mf.CrossSection:
    return mf.CrossSection.batch_boolean(
        [mf.CrossSection([ccw(basin_rect())]),
         mf.CrossSection([ccw(opening_rect())]),
         channel_polygon()], mf.OpType.Add)


def build_basin() -> mf.Manifold:
    b, t = BASIN_INNER_HALF, WALL
    outer_basin = box(-b - t, b + t, -b - t, b + t, -FLOOR, RIM_HEIGHT)
    # channel walls: the channel outline offset outward by the wall thickness
    # (mitred, so the walls repeat the silhouette outside too), clipped so it
    # starts inside the basin's wall rather than on its inner face
    ch_outer = channel_polygon().offset(t, mf.JoinType.Miter, 4.0)
    clip = mf.CrossSection([ccw([(CHANNEL_X0 - t / 2, -10.0), (100.0, -10.0),
                                 (100.0, 10.0), (CHANNEL_X0 - t / 2, 10.0)])])
    ch_outer = mf.CrossSection.batch_boolean([ch_outer, clip], mf.OpType.Intersect)
    outer = mf.Manifold.batch_boolean(
        [outer_basin, prism_z(ch_outer, -FLOOR, RIM_HEIGHT)], mf.OpType.Add)
    top = RIM_HEIGHT + 0.5     # cavities pass through the top: open basin
    cavity = prism_z(water_region(), 0.0, top)
    return mf.Manifold.batch_boolean([outer, cavity], mf.OpType.Subtract)


# --------------------------------------------------------------------------
# Canonical mesh, verification, OBJ
# --------------------------------------------------------------------------
class MeshError(Exception):
    pass


def canonical_mesh(solid: mf.Manifold, decimals: int = ROUND):
    if solid.status() != mf.Error.NoError:
        raise MeshError(f"manifold3d status {solid.status()}")
    mesh = solid.to_mesh64()          # double precision (to_mesh is float32)
    pos = np.asarray(mesh.vert_properties, dtype=np.float64)[:, :3]
    tri = np.asarray(mesh.tri_verts, dtype=np.int64)
    pos = np.round(pos, decimals) + 0.0          # + 0.0 turns -0.0 into 0.0
    # weld by (rounded) position
    uniq, inverse = np.unique(pos, axis=0, return_inverse=True)
    tri = inverse.reshape(-1)[tri]
    # drop triangles that collapsed by rounding (verification then fails if
    # that opened the surface)
    keep = (tri[:, 0] != tri[:, 1]) & (tri[:, 1] != tri[:, 2]) & (tri[:, 0] != tri[:, 2])
    tri = tri[keep]
    # rotate each triangle so its smallest index comes first (orientation kept)
    r = np.argmin(tri, axis=1)
    tri = np.stack([tri[np.arange(len(tri)), (r + k) % 3] for k in range(3)], axis=1)
    order = np.lexsort((tri[:, 2], tri[:, 1], tri[:, 0]))
    return uniq, tri[order]


def verify(name, pos, tri, expected_volume=None):
    """Closed, welded, consistently oriented, single-component, genus-0 mesh.
    Returns a statistics dict; raises MeshError on any failure."""
    nv, nt = len(pos), len(tri)
    # directed edges: each exactly once
    d = np.concatenate([tri[:, [0, 1]], tri[:, [1, 2]], tri[:, [2, 0]]])
    dk = d[:, 0] * nv + d[:, 1]
    _, dcount = np.unique(dk, return_counts=True)
    if dcount.max() != 1:
        raise MeshError(f"{name}: {int((dcount > 1).sum())} directed edges used "
                        "more than once (inconsistent orientation or non-manifold)")
    # undirected edges: each exactly twice
    u = np.sort(d, axis=1)
    uk = u[:, 0] * nv + u[:, 1]
    ukeys, ucount = np.unique(uk, return_counts=True)
    if ucount.min() != 2 or ucount.max() != 2:
        raise MeshError(f"{name}: edges used by !=2 triangles: "
                        f"{int((ucount == 1).sum())} boundary, "
                        f"{int((ucount > 2).sum())} non-manifold")
    ne = len(ukeys)
    used = np.unique(tri)
    if len(used) != nv:
        raise MeshError(f"{name}: {nv - len(used)} unreferenced vertices")
    # connected components (union-find over triangle edges)
    parent = np.arange(nv)

    def find(a):
        while parent[a] != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        return a
    for a, b in u[::1]:
        ra, rb = find(a), find(b)
        if ra != rb:
            parent[max(ra, rb)] = min(ra, rb)
    comps = len({find(a) for a in range(nv)})
    if comps != 1:
        raise MeshError(f"{name}: {comps} connected components, expected 1")
    euler = nv - ne + nt
    genus = (2 - euler) // 2
    if euler != 2:
        raise MeshError(f"{name}: Euler characteristic {euler}, expected 2")
    p0, p1, p2 = pos[tri[:, 0]], pos[tri[:, 1]], pos[tri[:, 2]]
    cr = np.cross(p1 - p0, p2 - p0)
    area2 = np.linalg.norm(cr, axis=1)
    if area2.min() <= 1e-10:
        raise MeshError(f"{name}: degenerate triangle (area {area2.min() / 2:.3g} m^2)")
    volume = float(np.einsum("ij,ij->i", p0, np.cross(p1, p2)).sum() / 6.0)
    if volume <= 0:
        raise MeshError(f"{name}: volume {volume} <= 0 (inward-facing)")
    if expected_volume is not None and abs(volume - expected_volume) > 1e-6:
        raise MeshError(f"{name}: volume {volume:.9f} m^3, expected "
                        f"{expected_volume:.9f} m^3")
    elen = np.linalg.norm(pos[u[:, 0]] - pos[u[:, 1]], axis=1)
    return {
        "vertices": int(nv), "triangles": int(nt), "edges": int(ne),
        "edges_used_twice": True, "consistently_oriented": True,
        "components": comps, "euler_characteristic": int(euler), "genus": int(genus),
        "volume_m3": round(volume, 9), "area_m2": round(float(area2.sum() / 2), 9),
        "min_triangle_area_m2": float(f"{area2.min() / 2:.3g}"),
        "max_edge_m": round(float(elen.max()), 6),
        "bbox_min": [round(float(v), 6) for v in pos.min(axis=0)],
        "bbox_max": [round(float(v), 6) for v in pos.max(axis=0)],
    }


def fmt(v: float) -> str:
    s = f"{v:.{ROUND}f}".rstrip("0").rstrip(".")
    return "0" if s in ("-0", "") else s


def obj_text(title, pos, tri, stats) -> str:
    lines = [f"# {title}",
             "# generated by scenes/generate_wedge_fountain.py -- do not edit by hand",
             "# units: metres, Z up; closed, welded, manifold, outward-facing "
             "(counter-clockwise seen from outside)",
             f"# vertices {stats['vertices']}  triangles {stats['triangles']}  "
             f"edges {stats['edges']}  genus {stats['genus']}"]
    lines += [f"v {fmt(x)} {fmt(y)} {fmt(z)}" for x, y, z in pos]
    lines += [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in tri]
    return "\n".join(lines) + "\n"


# --------------------------------------------------------------------------
# Derived scene coordinates
# --------------------------------------------------------------------------
def polygon_list(cs: mf.CrossSection):
    polys = cs.to_polygons()
    if len(polys) != 1:
        raise MeshError(f"water region has {len(polys)} contours, expected 1")
    pts = [(round(float(x), 6) + 0.0, round(float(y), 6) + 0.0) for x, y in polys[0]]
    pts = ccw(pts)
    # drop collinear points, start at the lexicographically smallest vertex
    out = []
    n = len(pts)
    for k in range(n):
        a, b, c = pts[k - 1], pts[k], pts[(k + 1) % n]
        if abs((b[0] - a[0]) * (c[1] - b[1]) - (b[1] - a[1]) * (c[0] - b[0])) > 1e-12:
            out.append(b)
    s = out.index(min(out))
    return [[fmt_num(x), fmt_num(y)] for x, y in out[s:] + out[:s]]


def fmt_num(v: float):
    return float(fmt(v))


def scene_data(col_stats, basin_stats):
    top = N_ELEMENTS - 1
    o, oy, z0 = 0.0, element_offset(top), top * EDGE
    ua = z0 + 0.5 * sum(UPPER_NOTCH_Z)
    la = z0 + 0.5 * sum(LOWER_NOTCH_Z)
    apex_up_x = o + HALF - NOTCH_DEPTH
    apex_lo_x = o - HALF + NOTCH_DEPTH
    x_end = CHANNEL_X0 + CHANNEL_LENGTH
    region = water_region()
    ch_poly = polygon_list(channel_polygon())
    mask = polygon_list(region)
    g0 = [-BASIN_INNER_HALF - GRID_MARGIN, -BASIN_INNER_HALF - GRID_MARGIN]
    gsize = [x_end + GRID_MARGIN - g0[0], 2 * (BASIN_INNER_HALF + GRID_MARGIN)]
    gres = [int(round(s / GRID_CELL)) for s in gsize]
    ylo = min(p[1] for p in ch_poly) - 0.01
    yhi = max(p[1] for p in ch_poly) + 0.01
    r = lambda v: fmt_num(v)  # noqa: E731
    return {
        "generator": "scenes/generate_wedge_fountain.py",
        "units": "m, z up, basin floor at z = 0",
        "column": {
            "mesh": "column.obj", "elements": N_ELEMENTS, "edge": EDGE,
            "element_offsets_y": [r(element_offset(i)) for i in range(N_ELEMENTS)],
            "height": r(N_ELEMENTS * EDGE),
            "notch": {"opening": NOTCH_OPEN, "depth": NOTCH_DEPTH,
                      "upper_on_plus_x_local_z": list(UPPER_NOTCH_Z),
                      "lower_on_minus_x_local_z": list(LOWER_NOTCH_Z)},
            "stats": col_stats,
        },
        "emitters": {
            "top_upper_middle_edge": {
                "a": [r(apex_up_x), r(oy - HALF), r(ua)], "b": [r(apex_up_x), r(oy + HALF), r(ua)],
                "outflow_direction": unit([HALF - (HALF - NOTCH_DEPTH),
                                           0.0, -0.5 * NOTCH_OPEN]),
                "note": "apex of the +x notch of the top element; water runs "
                        "out over the notch's lower flank towards +x"},
            "top_lower_middle_edge": {
                "a": [r(apex_lo_x), r(oy - HALF), r(la)], "b": [r(apex_lo_x), r(oy + HALF), r(la)],
                "outflow_direction": unit([-NOTCH_DEPTH, 0.0, -0.5 * NOTCH_OPEN]),
                "note": "apex of the -x notch of the top element; water runs "
                        "out over the notch's lower flank towards -x"},
        },
        "basin": {
            "mesh": "basin.obj",
            "inner_rectangle": [[-BASIN_INNER_HALF, -BASIN_INNER_HALF],
                                [BASIN_INNER_HALF, BASIN_INNER_HALF]],
            "wall": WALL, "floor_thickness": FLOOR, "rim_height": RIM_HEIGHT,
            "opening": [[r(p[0]), r(p[1])] for p in opening_rect()],
            "stats": basin_stats,
        },
        "channel": {
            "start_x": r(CHANNEL_X0), "end_x": r(x_end), "length": r(CHANNEL_LENGTH),
            "inner_polygon": ch_poly,
        },
        "water": {
            "level": WATER_LEVEL, "ground": 0.0,
            "mask_polygon": mask,
            "drain_region": [[r(x_end - DRAIN_LENGTH), r(ylo)], [r(x_end), r(ylo)],
                             [r(x_end), r(yhi)], [r(x_end - DRAIN_LENGTH), r(yhi)]],
            "grid": {"origin": [r(g0[0]), r(g0[1])], "size": [r(gsize[0]), r(gsize[1])],
                     "resolution": gres, "cell": GRID_CELL},
            "area_m2": round(float(region.area()), 6),
        },
    }


def to_json(obj, indent=0) -> str:
    """Stable JSON: sorted keys, one key per line, number lists kept inline."""
    pad = "  " * (indent + 1)
    if isinstance(obj, dict):
        items = [f'{pad}{json.dumps(k)}: {to_json(obj[k], indent + 1)}'
                 for k in sorted(obj)]
        return "{\n" + ",\n".join(items) + "\n" + "  " * indent + "}"
    if isinstance(obj, list) and any(isinstance(v, (dict, list)) for v in obj) \
            and not all(isinstance(v, list) and all(isinstance(c, (int, float))
                                                    for c in v) for v in obj):
        items = [pad + to_json(v, indent + 1) for v in obj]
        return "[\n" + ",\n".join(items) + "\n" + "  " * indent + "]"
    return json.dumps(obj, separators=(", ", ": "))


def unit(v):
    n = math.sqrt(sum(c * c for c in v))
    return [round(c / n, 6) + 0.0 for c in v]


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
