# expect: 7:17: emitters.jet: module 'pool' (test_pool) holds no particles
fountain: 1
modules:
  air: {type: test_ballistic}
  pool: {type: test_pool}
emitters:
  jet: {module: pool, shape: point, position: [0, 0, 0], rate: 1, particle_mass: 0.01}
