# expect: 3:30: simulation.gravity[2]: NaN is not a valid value
fountain: 1
simulation: {gravity: [0, 0, .nan]}
modules:
  air: {type: test_ballistic}
