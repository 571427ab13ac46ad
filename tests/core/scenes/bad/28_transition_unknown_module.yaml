# expect: 6:21: transition: unknown module 'spray'
fountain: 1
modules:
  air: {type: test_ballistic}
transitions:
  - {from: air, to: spray, on: out}
