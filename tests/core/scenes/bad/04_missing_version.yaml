# expect: 2:1: missing 'fountain: 1'
modules:
  air: {type: test_ballistic}
