# A synthetic film (test_film: a fixed thickness field on the cube's upper
# half) and a ballistic jet: what the output run writes for a film module.
fountain: 1
simulation:
  dt: 0.01
  frame_rate: 25
  duration: 0.12
  seed: 3
  bounds: {min: [-5, -5, -5], max: [5, 5, 5]}
geometry:
  cube: {mesh: cube.obj}
  floor: {mesh: cube.obj, translate: [0, 0, -2]}
modules:
  film:
    type: test_film
    geometry: cube
    thickness: 0.001
    wet_above: 0.5
  air:
    type: test_ballistic
emitters:
  jet:
    module: air
    shape: point
    position: [0.5, 0.5, 2]
    rate: 0.1
    particle_mass: 0.001
    velocity: [0, 0, 1]
output:
  preview: false
  film_mesh: true
  geometry: true
  particles: true
