# expect: 6:13: modules.air.frozen: expected true or false, got 'maybe'
fountain: 1
modules:
  air:
    type: test_ballistic
    frozen: maybe
