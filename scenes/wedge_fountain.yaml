# Wedge-cube fountain: the default run (the low-intensity regime).
#
# The report's reference scene (docs/wedge-fountain.md, ALGORITHMS.md §5):
# a column of six wedge-cut 0.5 m cube elements standing in a 2.4 m square
# basin, a 3 m channel with the column's silhouette leaving it in +x, water
# welling out of the top element's middle edge.
# Default intensity = the low regime (wedge_fountain_low.yaml); for the curtain
# see wedge_fountain_high.yaml or --set emitters.top.rate=0.4.
#
# DRAFT: every physical parameter below marked "first guess" is an untuned
# starting value, to be tuned once the engine runs the scene.
# Geometry and coordinates come from scenes/generate_wedge_fountain.py
# (scenes/meshes/wedge_fountain.json); regenerate there, not by hand.
fountain: 1

simulation:
  dt: 0.004166666666666667          # 1/240 s: 10 steps per frame
  frame_rate: 24
  duration: 10
  gravity: [0, 0, -9.81]
  seed: 1
  bounds:                           # scene box plus margin; outside is culled
    min: [-1.6, -1.6, -0.5]
    max: [4.7, 1.6, 3.6]

geometry:
  column:                           # one welded, closed surface (union)
    mesh: meshes/column.obj
    translate: [0, 0, 0]
    rotate_deg: [0, 0, 0]
    scale: 1
  basin:                            # basin + channel, one closed solid
    mesh: meshes/basin.obj
    translate: [0, 0, 0]
    rotate_deg: [0, 0, 0]
    scale: 1
    restitution: 0.1                # first guess
    friction: 0.5                   # first guess

modules:
  film:
    type: surface
    geometry: column
    # Particles of 1e-4 kg have r = 2.9 mm.  Dry terminal speed on a vertical
    # face v = m g / friction = 0.15 m/s; on a fully wet film
    # (wet_friction_factor 0.25) 0.6 m/s.  Adhesion holds
    # adhesion*pi*r^2/m = 13 m/s^2 > g, so the film clings to the overhanging
    # (inward-running) faces unless it is fast at a convex edge.
    friction: 0.0065                # kg/s, first guess
    adhesion: 50                    # N/m^2, first guess
    roughness:
      amplitude: 0.3                # first guess
      scale: 0.05                   # m, first guess
    wetmap:
      resolution: 8                 # texels per triangle side (the report's 8x8)
      drying_rate: 0.5              # 1/s, first guess
      wet_friction_factor: 0.25     # first guess
  spray:
    type: spray
    colliders: [basin]              # the column is claimed by film (spray -> surface)
  pool:
    type: wave
    origin: [-1.25, -1.25]          # grid over basin + channel, 2 cm cells
    size: [5.6, 2.5]
    resolution: [280, 125]
    level: 0.25                     # still water 0.25 m above the floor (rim at 0.35)
    ground: 0                       # flat floor of basin and channel at z = 0
    # basin inner rectangle + wall opening + channel (the column's silhouette
    # laid flat), counter-clockwise; walls reflect.  The column's footprint
    # (x -0.3..0.3, y -0.25..0.25) is not cut out.
    mask: [
        [-1.2, -1.2], [1.2, -1.2], [1.2, -0.2], [1.35, -0.2], [1.45, 0.05], [1.55, -0.2],
        [1.8, -0.2], [1.8, -0.3], [1.85, -0.3], [1.95, -0.05], [2.05, -0.3], [2.3, -0.3],
        [2.3, -0.2], [2.35, -0.2], [2.45, 0.05], [2.55, -0.2], [2.8, -0.2], [2.8, -0.3],
        [2.85, -0.3], [2.95, -0.05], [3.05, -0.3], [3.3, -0.3], [3.3, -0.2], [3.35, -0.2],
        [3.45, 0.05], [3.55, -0.2], [3.8, -0.2], [3.8, -0.3], [3.85, -0.3], [3.95, -0.05],
        [4.05, -0.3], [4.3, -0.3], [4.3, 0.2], [4.25, 0.2], [4.15, -0.05], [4.05, 0.2],
        [3.8, 0.2], [3.8, 0.3], [3.75, 0.3], [3.65, 0.05], [3.55, 0.3], [3.3, 0.3],
        [3.3, 0.2], [3.25, 0.2], [3.15, -0.05], [3.05, 0.2], [2.8, 0.2], [2.8, 0.3],
        [2.75, 0.3], [2.65, 0.05], [2.55, 0.3], [2.3, 0.3], [2.3, 0.2], [2.25, 0.2],
        [2.15, -0.05], [2.05, 0.2], [1.8, 0.2], [1.8, 0.3], [1.75, 0.3], [1.65, 0.05],
        [1.55, 0.3], [1.2, 0.3], [1.2, 1.2], [-1.2, 1.2]
    ]
    damping: 0.02                   # tau, first guess
    drain:
      region: [[4.05, -0.31], [4.3, -0.31], [4.3, 0.31], [4.05, 0.31]]   # last 0.25 m of the channel
      rate: 1.0                     # first guess (outflow capacity; above the high regime's inflow)

emitters:
  top:
    # The top element's upper middle edge: the apex of its +x notch.  Water
    # runs out over the notch's lower flank towards +x.
    # Intensity: --set emitters.top.rate=...  (low 0.05, high 0.4 kg/s).
    module: film
    shape: segment
    a: [-0.05, -0.25, 2.85]
    b: [-0.05, 0.25, 2.85]
    rate: 0.05                    # kg/s, first guess
    particle_mass: 0.0001           # kg, first guess (the same in both regimes)
    velocity: [0.928477, 0, -0.371391]   # direction: down the notch flank
    speed_spread: 0.2               # first guess
    start: 0
    stop: .inf
    # a 0.5 m x 4 mm slot: exit speed = rate / (1000 * 0.002) = 0.025 m/s
    outlet_area: 0.002              # m^2, first guess
  # The lower middle edge (apex of the -x notch) can emit too; left out so
  # that emitters.top.rate stays the one intensity knob:
  # top_lower:
  #   module: film
  #   shape: segment
  #   a: [-0.05, -0.25, 2.65]
  #   b: [-0.05, 0.25, 2.65]
  #   rate: 0.05
  #   particle_mass: 0.0001
  #   velocity: [-0.928477, 0, -0.371391]
  #   speed_spread: 0.2
  #   outlet_area: 0.002

# transitions: omitted, the defaults are wired (surface->spray, spray->surface,
# surface->wave, spray->wave).

output:
  dir: out/wedge_fountain
  every: 1
  preview:
    size: [960, 540]
    camera:
      eye: [-1.0, -6.6, 3.3]
      target: [1.45, 0, 1.05]
      up: [0, 0, 1]
      fov: 40                       # vertical, degrees
  spray_vdb:
    voxel: 0.005                    # m
    radius_scale: 1.5               # first guess
    mesh: false
