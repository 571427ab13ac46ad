# expect: 5:10: output: unknown key 'previews' (did you mean 'preview'?)
fountain: 1
modules:
  air: {type: test_ballistic}
output: {previews: false}
