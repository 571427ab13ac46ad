# expect: 4:20: simulation.wind.velocity: expected a list of 3 values, got 2
fountain: 1
simulation:
  wind: {velocity: [1, 2]}
modules:
  air: {type: test_ballistic}
