# Two restartable test modules (their state is all in their particles), an
# emitter with a fractional rate (its owed mass carries over a restart).
fountain: 1
simulation:
  dt: 0.01
  frame_rate: 10
  duration: 2
  seed: 11
  bounds: {min: [-3, -3, -3], max: [3, 3, 5]}
modules:
  upper: {type: test_ballistic, exit_height: 0.0}
  lower: {type: test_ballistic}
emitters:
  jet: {module: upper, shape: disk, center: [0, 0, 1], radius: 0.2, rate: 0.37, particle_mass: 0.0003,
        velocity: [1.5, 0, 1], speed_spread: 0.4}
transitions:
  - {from: upper, to: lower, on: out}
output:
  preview: false
