# expect: 6:19: modules.air.extra.gain: 11 is out of range [0, 10]
fountain: 1
modules:
  air:
    type: test_ballistic
    extra: {gain: 11}
