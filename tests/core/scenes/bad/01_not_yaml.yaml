# expect: 4:1: invalid YAML: end of sequence flow not found
fountain: 1
modules: [unclosed
