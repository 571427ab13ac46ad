# expect: 5:3: duplicate key 'air' (first at line 4)
fountain: 1
modules:
  air: {type: test_ballistic}
  air: {type: test_pool}
