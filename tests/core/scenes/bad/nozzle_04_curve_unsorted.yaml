# expect: 9:40: emitters.jet.rate.keys[2]: time 1.5 s is not after the previous key's 2 s
fountain: 1
modules:
  air: {type: test_ballistic}
emitters:
  jet:
    module: air
    position: [0, 0, 0]
    rate: {keys: [[0, 0.1], [2, 0.3], [1.5, 0.2]], interpolation: step}
    particle_mass: 0.001
    nozzle: {type: jet, diameter: 0.01}
