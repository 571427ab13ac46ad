# expect: 2:11: unsupported scene format version '2'
fountain: 2
modules:
  air: {type: test_ballistic}
