# Jet show: the third reference scene (docs/nozzles.md).
#
# A 9 m x 2.6 m basin (scenes/generate_jet_show.py writes its mesh) with a
# row of five smooth jets that chase each other (step pump programs), two
# head-driven jets sweeping to and fro (a linear tilt program), and a
# crown: a ring of ten jets tilted inwards whose pump ramps up, down and up
# again (smooth). A gusty wind blows across the basin; the spray feels it
# through its drag. Everything falls into the pool.
fountain: 1

simulation:
  dt: 0.004166666666666667          # 1/240 s
  frame_rate: 24
  duration: 10
  seed: 11
  bounds: {min: [-5.5, -3.5, -0.5], max: [5.5, 3.5, 5]}
  wind:
    velocity: [0, 1.0, 0]           # m/s across the basin
    gust: {amplitude: 0.8, scale: 4, period: 2.5}

geometry:
  basin:
    mesh: meshes/jet_show_basin.obj  # inner floor at z = 0, rim at 0.45 m
    restitution: 0.1
    friction: 0.5

modules:
  spray:
    type: spray
    colliders: [basin]
    # Per unit mass, for a drop of the jets' mean size (about 15 mm):
    # c2 = 3 Cd rho_air / (4 rho_water d) with Cd = 0.47.
    drag: {linear: 0.0, quadratic: 0.028}
    max_age: 6
  pool:
    type: wave
    origin: [-4.35, -1.15]          # the basin's inside, 5 cm cells
    size: [8.7, 2.3]
    resolution: [175, 47]
    level: 0.25
    ground: 0
    damping_rate: 4.85
    splash: {threshold: 1.5}

emitters:
  # The chase: jet i runs for 1 s every 2.5 s, 0.5 s after jet i - 1.
  # 18 L/min through 8 mm: 5.97 m/s, 1.8 m high.
  row_0: {module: spray, position: [-3, 0, 0.3], particle_mass: 2e-4,
          flow: {interpolation: step, keys: [[0, 18], [1, 0], [2.5, 18], [3.5, 0], [5, 18], [6, 0], [7.5, 18], [8.5, 0]]},
          nozzle: {type: jet, diameter: 0.008, breakup_length: 1.0}}
  row_1: {module: spray, position: [-1.5, 0, 0.3], particle_mass: 2e-4,
          flow: {interpolation: step, keys: [[0, 0], [0.5, 18], [1.5, 0], [3, 18], [4, 0], [5.5, 18], [6.5, 0], [8, 18], [9, 0]]},
          nozzle: {type: jet, diameter: 0.008, breakup_length: 1.0}}
  row_2: {module: spray, position: [0, 0, 0.3], particle_mass: 2e-4,
          flow: {interpolation: step, keys: [[0, 0], [1, 18], [2, 0], [3.5, 18], [4.5, 0], [6, 18], [7, 0], [8.5, 18], [9.5, 0]]},
          nozzle: {type: jet, diameter: 0.008, breakup_length: 1.0}}
  row_3: {module: spray, position: [1.5, 0, 0.3], particle_mass: 2e-4,
          flow: {interpolation: step, keys: [[0, 0], [1.5, 18], [2.5, 0], [4, 18], [5, 0], [6.5, 18], [7.5, 0], [9, 18], [10, 0]]},
          nozzle: {type: jet, diameter: 0.008, breakup_length: 1.0}}
  row_4: {module: spray, position: [3, 0, 0.3], particle_mass: 2e-4,
          flow: {interpolation: step, keys: [[0, 0], [2, 18], [3, 0], [4.5, 18], [5.5, 0], [7, 18], [8, 0], [9.5, 18]]},
          nozzle: {type: jet, diameter: 0.008, breakup_length: 1.0}}
  # The sweep: two jets on a 1.2 m head swinging +-30 degrees along the
  # basin in opposite phase (tilt about y).
  sweep_west: {module: spray, position: [-2.25, -0.7, 0.3], rate: 0.12, particle_mass: 2e-4,
               nozzle: {type: jet, diameter: 0.006, head: 1.2,
                        tilt: {keys: [[0, -30], [2.5, 30], [5, -30], [7.5, 30], [10, -30]]}}}
  sweep_east: {module: spray, position: [2.25, -0.7, 0.3], rate: 0.12, particle_mass: 2e-4,
               nozzle: {type: jet, diameter: 0.006, head: 1.2,
                        tilt: {keys: [[0, 30], [2.5, -30], [5, 30], [7.5, -30], [10, 30]]}}}
  # The crown: ten 4 mm jets on a 0.7 m circle round the middle jet,
  # 10 degrees inwards; 40 L/min in all at full flow (5.3 m/s a jet).
  crown: {module: spray, position: [0, 0, 0.3], particle_mass: 2e-4,
          flow: {interpolation: smooth, keys: [[0, 0], [1.5, 40], [4, 40], [5, 12], [6.5, 45], [9, 45], [10, 0]]},
          nozzle: {type: ring, count: 10, radius: 0.7, diameter: 0.004, tilt: -10}}

# transitions: the defaults (spray -> wave through its impact port, splash
# back to spray).

output:
  dir: out/jet_show
  preview:
    size: [960, 540]
    camera: {eye: [1.2, -8.2, 2.6], target: [0, 0, 0.8], up: [0, 0, 1], fov: 44}
