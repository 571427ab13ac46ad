# expect: 6:18: modules.air.exit_height: expected a number, got 'high'
fountain: 1
modules:
  air:
    type: test_ballistic
    exit_height: high
