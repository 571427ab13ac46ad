fountain: 1
simulation:
  dt: 0.01
  frame_rate: 25
  duration: 1
  seed: 7
  bounds: {min: [-10, -10, -10], max: [10, 10, 10]}
geometry:
  floor: {mesh: ../data/tri.obj, translate: [0, 0, -1]}
modules:
  air:
    type: test_ballistic
    exit_height: -0.5
  pool:
    type: test_pool
    level: -2
    drain_rate: 0.01
emitters:
  jet:
    module: air
    shape: disk
    center: [0, 0, 1]
    radius: 0.1
    rate: 0.2
    particle_mass: 0.001
    velocity: [1, 0, 2]
    speed_spread: 0.1
output:
  preview: false
