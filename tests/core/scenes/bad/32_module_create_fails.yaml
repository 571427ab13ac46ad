# expect: 5:5: modules.air (test_ballistic): intentional failure
fountain: 1
modules:
  air:
    type: test_ballistic
    fail_create: true
