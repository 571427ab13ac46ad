# expect: 2:1: the scene has no modules
fountain: 1
simulation: {dt: 0.01}
