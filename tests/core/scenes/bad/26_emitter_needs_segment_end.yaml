# expect: 6:8: emitters.jet: shape 'segment' needs 'b'
fountain: 1
modules:
  air: {type: test_ballistic}
emitters:
  jet: {module: air, shape: segment, a: [0, 0, 0], rate: 1, particle_mass: 0.01}
