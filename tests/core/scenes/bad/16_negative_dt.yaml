# expect: 3:18: simulation.dt: -0.01 is out of range
fountain: 1
simulation: {dt: -0.01}
modules:
  air: {type: test_ballistic}
