# expect: 3:22: simulation.bounds: min must be below max
fountain: 1
simulation: {bounds: {min: [1, 1, 1], max: [0, 2, 2]}}
modules:
  air: {type: test_ballistic}
