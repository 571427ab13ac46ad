# expect: 6:17: emitters.jet: unknown module 'water'
fountain: 1
modules:
  air: {type: test_ballistic}
emitters:
  jet: {module: water, shape: point, position: [0, 0, 0], rate: 1, particle_mass: 0.01}
