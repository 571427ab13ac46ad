# expect: 9:11: emitters.jet.rate: 1e25 is out of range [0, 1e+20] kg/s
fountain: 1
modules:
  air: {type: test_ballistic}
emitters:
  jet:
    module: air
    shape: point
    rate: 1e25
    position: [0, 0, 0]
    particle_mass: 1e22
