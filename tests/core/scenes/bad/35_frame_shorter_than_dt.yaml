# expect: 3:35: simulation.frame_rate: a frame
fountain: 1
simulation: {dt: 0.1, frame_rate: 100}
modules:
  air: {type: test_ballistic}
