# expect: 4:17: geometry.floor.mesh: file not found
fountain: 1
geometry:
  floor: {mesh: does_not_exist.obj}
modules:
  air: {type: test_ballistic}
