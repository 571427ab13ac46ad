# Wedge-cube fountain, low intensity: a film that glides down the column.
#
# The report's reference scene (docs/wedge-fountain.md):
# a column of six wedge-cut 0.5 m cube elements standing in a 2.4 m square
# basin, a 3 m channel with the column's silhouette leaving it in +x, water
# welling out of the top element's middle edge.
# Low regime: 0.05 kg/s; the film glides down the column, also over the
# inward-running (overhanging) faces, into the basin, and drains via the channel.
#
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
    restitution: 0.1
    friction: 0.5

modules:
  film:
    type: surface
    geometry: column
    model: film                     # a film's laws (docs/physics.md)
    # Physical constants throughout (docs/wedge-fountain.md, "Physical
    # constants"): the flow sets the film's Nusselt speed u = g sin(theta)
    # h^2 / (3 nu), about 0.4 m/s for the low regime's 0.17 kg/(m s), 1.3-1.6
    # m/s for the high regime's 1.3 kg/(m s).  At a convex edge the film stays
    # while its Weber number 6/5 rho v^2 h / sigma is at most 1 + 2/(1 - cos
    # bend) (7.8 at the column's 45-degree edges; plus the adhesion's
    # (edge_radius + h) k_a / (rho h)), and the film decides, not a particle
    # (film_separation): the low film wraps round the lips into the
    # overhanging flanks, the high one shoots off them as a curtain.
    viscosity: 1.0e-6               # m^2/s, water
    kernel_radius: 0.05             # m: some 130 particles of the low film in the kernel
    adhesion: 50                    # N/m^2: a pendant drop's hold on wet stone gives 43
    surface_tension: 0.072          # N/m, water
    edge_radius: 0.005              # m: a pencil-rounded stone arris (sawn: under 1 mm; eased: 1-3 mm)
    film_separation: true           # the edge test on the film's velocity, not the particle's
    roughness:
      amplitude: 0.3
      scale: 0.05                   # m
    wetmap:
      resolution: 8                 # texels per triangle side (the report's 8x8)
      drying_rate: 0.05             # 1/s: the stone stays visibly wet for tens of seconds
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
        [-1.2, -1.2], [1.2, -1.2], [1.2, -0.25], [1.35, -0.25], [1.5, -0.1], [1.65, -0.25],
        [1.85, -0.25], [2, -0.1], [2.15, -0.25], [2.35, -0.25], [2.5, -0.1], [2.65, -0.25],
        [2.85, -0.25], [3, -0.1], [3.15, -0.25], [3.35, -0.25], [3.5, -0.1], [3.65, -0.25],
        [3.85, -0.25], [4, -0.1], [4.15, -0.25], [4.3, -0.25], [4.3, 0.25], [4.25, 0.25],
        [4.1, 0.1], [3.95, 0.25], [3.75, 0.25], [3.6, 0.1], [3.45, 0.25], [3.25, 0.25],
        [3.1, 0.1], [2.95, 0.25], [2.75, 0.25], [2.6, 0.1], [2.45, 0.25], [2.25, 0.25],
        [2.1, 0.1], [1.95, 0.25], [1.75, 0.25], [1.6, 0.1], [1.45, 0.25], [1.2, 0.25],
        [1.2, 1.2], [-1.2, 1.2]
    ]
    damping_rate: 4.85              # 1/s: the flow decays as exp(-4.85 t)
    drain:
      region: [[4.05, -0.26], [4.3, -0.26], [4.3, 0.26], [4.05, 0.26]]   # last 0.25 m of the channel
      level: 0.25                   # the channel's end holds the still-water level: what flows in, flows out

emitters:
  top:
    # The top element's upper middle edge: the apex of its +x notch.  Water
    # runs out over the notch's lower flank towards +x.
    # Intensity: --set emitters.top.rate=...  (low 0.05, high 0.4 kg/s).
    module: film
    shape: segment
    a: [0.1, -0.15, 2.8]
    b: [0.1, 0.15, 2.8]
    rate: 0.05                    # kg/s
    particle_mass: 2.5e-5           # kg (the same in both regimes; 1e-4 is not converged)
    velocity: [0.707107, 0, -0.707107]   # direction: down the notch flank
    speed_spread: 0.2
    start: 0
    stop: .inf
    # a 0.30 m (the segment a-b) x 6.7 mm slot: exit speed = rate / (1000 * 0.002) = 0.025 m/s
    outlet_area: 0.002              # m^2
  # The lower middle edge (apex of the -x notch) can emit too; left out so
  # that emitters.top.rate stays the one intensity knob:
  # top_lower:
  #   module: film
  #   shape: segment
  #   a: [-0.1, -0.15, 2.7]
  #   b: [-0.1, 0.15, 2.7]
  #   rate: 0.05
  #   particle_mass: 2.5e-5
  #   velocity: [-0.707107, 0, -0.707107]
  #   speed_spread: 0.2
  #   outlet_area: 0.002

# transitions: omitted, the defaults are wired (surface->spray, spray->surface,
# surface->wave, spray->wave, and the pool's splash wave->spray and overflow
# wave->surface).

output:
  dir: out/wedge_fountain_low
  every: 1
  preview:
    size: [960, 540]
    camera:
      eye: [4.2, -5.4, 2.8]            # looks at the notched +x face and the channel
      target: [0.9, 0, 1.15]
      up: [0, 0, 1]
      fov: 42                       # vertical, degrees
  spray_vdb:
    voxel: 0.005                    # m
    radius_scale: 1.5
    mesh: false
