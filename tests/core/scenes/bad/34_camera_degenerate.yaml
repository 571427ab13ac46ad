# expect: 5:34: output.preview.camera: eye and target coincide
fountain: 1
modules:
  air: {type: test_ballistic}
output: {preview: {camera: {eye: [1, 1, 1], target: [1, 1, 1]}}}
