# expect: 9:11: emitters.jet.rate: 1e+15 kg/s with particle_mass 0.0001 kg is 4.17e+16 particles per step
fountain: 1
modules:
  air: {type: test_ballistic}
emitters:
  jet:
    module: air
    shape: point
    rate: 1e15
    position: [0, 0, 0]
    particle_mass: 1e-4
