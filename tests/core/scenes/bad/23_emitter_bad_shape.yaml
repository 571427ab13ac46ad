# expect: 6:29: emitters.jet.shape: unknown shape 'cone'
fountain: 1
modules:
  air: {type: test_ballistic}
emitters:
  jet: {module: air, shape: cone, rate: 1, particle_mass: 0.01}
