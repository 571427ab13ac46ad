# expect: 11:20: emitters.jet.nozzle.type: unknown nozzle type 'spout'
fountain: 1
modules:
  air: {type: test_ballistic}
emitters:
  jet:
    module: air
    position: [0, 0, 0]
    rate: 0.2
    particle_mass: 0.001
    nozzle: {type: spout, diameter: 0.01}
