# expect: 4:3: module name 'my air' must be non-empty
fountain: 1
modules:
  my air: {type: test_ballistic}
