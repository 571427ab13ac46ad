# expect: 7:5: 'pool' is a field module and cannot receive particles
fountain: 1
modules:
  air: {type: test_ballistic}
  pool: {type: test_pool}
transitions:
  - {from: air, to: pool, on: out}
