# expect: 6:20: modules.air.extra.count: expected a whole number, got '2.5'
fountain: 1
modules:
  air:
    type: test_ballistic
    extra: {count: 2.5}
