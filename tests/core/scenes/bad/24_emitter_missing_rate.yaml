# expect: 6:8: emitters.jet: missing required key 'rate'
fountain: 1
modules:
  air: {type: test_ballistic}
emitters:
  jet: {module: air, shape: point, position: [0, 0, 0], particle_mass: 0.01}
