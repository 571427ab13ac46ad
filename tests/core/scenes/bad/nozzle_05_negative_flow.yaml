# expect: 9:32: emitters.jet.flow.keys[1]: value -3 is out of range
fountain: 1
modules:
  air: {type: test_ballistic}
emitters:
  jet:
    module: air
    position: [0, 0, 0]
    flow: {keys: [[0, 10], [1, -3]]}
    particle_mass: 0.001
    nozzle: {type: jet, diameter: 0.01}
