# expect: 6:81: emitters.jet.particle_mass: -0.01 is out of range
fountain: 1
modules:
  air: {type: test_ballistic}
emitters:
  jet: {module: air, shape: point, position: [0, 0, 0], rate: 1, particle_mass: -0.01}
