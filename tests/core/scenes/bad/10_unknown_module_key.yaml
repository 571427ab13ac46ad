# expect: 6:5: modules.air: unknown key 'exit_hieght' (did you mean 'exit_height'?)
fountain: 1
modules:
  air:
    type: test_ballistic
    exit_hieght: 2
