# expect: 8:45: emitters.jet.rate.interpolation: unknown 'cubic'
fountain: 1
modules:
  air: {type: test_ballistic}
emitters:
  jet:
    module: air
    rate: {keys: [[0, 0.1]], interpolation: cubic}
    position: [0, 0, 0]
    particle_mass: 0.001
    nozzle: {type: jet, diameter: 0.01}
