# expect: 4:17: geometry.floor: 
fountain: 1
geometry:
  floor: {mesh: ../../data/not_a_mesh.obj}
modules:
  air: {type: test_ballistic}
