# expect: 10:11: emitters.jet.flow: give either 'rate' (kg/s) or 'flow' (L/min), not both
fountain: 1
modules:
  air: {type: test_ballistic}
emitters:
  jet:
    module: air
    position: [0, 0, 0]
    rate: 0.1
    flow: 6
    particle_mass: 0.001
    nozzle: {type: jet, diameter: 0.01}
