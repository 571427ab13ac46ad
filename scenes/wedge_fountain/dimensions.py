"""Dimensions of the wedge-cube fountain (metres, Z up, basin floor at z = 0)."""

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
