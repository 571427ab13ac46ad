# expect: 6:84: emitters.jet.nozzle: a 'jet' nozzle needs an outlet size
fountain: 1
modules:
  air: {type: test_ballistic}
emitters:
  jet: {module: air, position: [0, 0, 0], rate: 0.2, particle_mass: 0.001, nozzle: {type: jet, direction: [0, 0, 1]}}
