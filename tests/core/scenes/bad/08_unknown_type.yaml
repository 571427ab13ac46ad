# expect: 4:15: unknown module type 'test_balistic' (did you mean 'test_ballistic'?)
fountain: 1
modules:
  air: {type: test_balistic}
