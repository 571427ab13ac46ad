# expect: 2:1: the scene must be a mapping
- just
- a list
