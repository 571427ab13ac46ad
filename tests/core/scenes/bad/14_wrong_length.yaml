# expect: 6:21: modules.air.extra.offset: expected a list of 2 values, got 3
fountain: 1
modules:
  air:
    type: test_ballistic
    extra: {offset: [1, 2, 3]}
