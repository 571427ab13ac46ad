"""The column, basin and channel as manifold3d solids (booleans of boxes and
prisms), and the plan-view outlines they are built from."""

from __future__ import annotations

import manifold3d as mf
import numpy as np

from .dimensions import (BASIN_INNER_HALF, CHANNEL_X0, COLUMN_MAX_EDGE, EDGE, FLOOR, HALF,
                         LOWER_NOTCH_Z, N_ELEMENTS, NOTCH_DEPTH, NOTCH_OPEN,
                         OPENING_OVERLAP, RIM_HEIGHT, SNAP, UPPER_NOTCH_Z, WALL,
                         element_offset)
from .mesh import canonical_mesh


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
