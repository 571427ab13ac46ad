# expect: 5:1: unknown top-level key 'emiters' (did you mean 'emitters'?)
fountain: 1
modules:
  air: {type: test_ballistic}
emiters: {}
