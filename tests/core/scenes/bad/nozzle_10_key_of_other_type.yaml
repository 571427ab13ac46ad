# expect: 11:41: emitters.jet.nozzle.count: not a parameter of a 'jet' nozzle
fountain: 1
modules:
  air: {type: test_ballistic}
emitters:
  jet:
    module: air
    position: [0, 0, 0]
    rate: 0.1
    particle_mass: 0.001
    nozzle: {type: jet, diameter: 0.01, count: 4}
