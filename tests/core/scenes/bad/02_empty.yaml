# expect: 1:1: the scene is empty
