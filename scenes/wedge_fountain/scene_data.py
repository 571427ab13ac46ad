"""The derived coordinates a scene needs (emitters, water mask, drain,
heightfield grid) and their stable JSON form."""

from __future__ import annotations

import json
import math

import manifold3d as mf

from .dimensions import (BASIN_INNER_HALF, CHANNEL_LENGTH, CHANNEL_X0, DRAIN_LENGTH, EDGE,
                         FLOOR, GRID_CELL, GRID_MARGIN, HALF, LOWER_NOTCH_Z, N_ELEMENTS,
                         NOTCH_DEPTH, NOTCH_OPEN, RIM_HEIGHT, UPPER_NOTCH_Z, WALL,
                         WATER_LEVEL, element_offset)
from .mesh import MeshError, fmt
from .solids import ccw, channel_polygon, opening_rect, water_region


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
