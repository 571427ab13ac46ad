# expect: 7:5: transitions[0]: missing required key 'on'
fountain: 1
modules:
  air: {type: test_ballistic}
  pool: {type: test_pool}
transitions:
  - {from: air, to: pool}
