"""The look of a shot, shared by the USD stage and the Blender render: dry
and wet stone, water. Plain constants, so Blender's Python loads this file
by path as it loads shot.py."""

# Stone: albedo of a light limestone; a fully wet texel darkens it to 0.45
# of that (the preview's factor) and makes it glossier.
STONE_DRY = (0.36, 0.34, 0.31)
WET_DARKENING = 0.45
ROUGHNESS_DRY = 0.8
ROUGHNESS_WET = 0.25

# Ground under the basin: darker, rougher earth-grey.
GROUND = (0.12, 0.11, 0.10)

# Water: clear, refractive.
WATER_IOR = 1.333
WATER_ROUGHNESS = 0.02
