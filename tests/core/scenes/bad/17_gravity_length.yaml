# expect: 3:23: simulation.gravity: expected a list of 3 values, got 2
fountain: 1
simulation: {gravity: [0, -9.81]}
modules:
  air: {type: test_ballistic}
