# expect: 9:11: emitters.jet.flow: -12 is out of range
fountain: 1
modules:
  air: {type: test_ballistic}
emitters:
  jet:
    module: air
    position: [0, 0, 0]
    flow: -12
    particle_mass: 0.001
    nozzle: {type: jet, diameter: 0.01}
