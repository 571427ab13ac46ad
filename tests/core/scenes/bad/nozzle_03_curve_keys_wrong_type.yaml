# expect: 9:33: emitters.jet.rate.keys[1][1]: expected a number, got 'high'
fountain: 1
modules:
  air: {type: test_ballistic}
emitters:
  jet:
    module: air
    position: [0, 0, 0]
    rate: {keys: [[0, 0.1], [1, high]]}
    particle_mass: 0.001
    nozzle: {type: jet, diameter: 0.01}
