# expect: 8:12: emitters.jet.shape: an emitter with a nozzle has no 'shape'
fountain: 1
modules:
  air: {type: test_ballistic}
emitters:
  jet:
    module: air
    shape: disk
    position: [0, 0, 0]
    rate: 0.1
    particle_mass: 0.001
    nozzle: {type: jet, diameter: 0.01}
