# expect: 4:37: geometry.floor: unknown key 'rotate' (did you mean 'rotate_deg'?)
fountain: 1
geometry:
  floor: {mesh: ../../data/tri.obj, rotate: [0, 0, 90]}
modules:
  air: {type: test_ballistic}
