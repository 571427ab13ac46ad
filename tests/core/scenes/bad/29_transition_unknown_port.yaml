# expect: 7:31: 'splosh' is neither an exit port of 'air'
fountain: 1
modules:
  air: {type: test_ballistic}
  pool: {type: test_pool}
transitions:
  - {from: air, to: pool, on: splosh}
