# Water welling out at the top edge of an inclined plate, running down it,
# flying off its lower edge into a pool (Python tests: surface + spray + wave).
fountain: 1
simulation:
  dt: 0.005
  frame_rate: 20
  duration: 1
  gravity: [0, 0, -9.81]
  seed: 5
  bounds: {min: [-1, -1, -0.5], max: [2, 1, 2]}
geometry:
  plate: {mesh: plate.obj}
modules:
  film:
    type: surface
    geometry: plate
  spray:
    type: spray
  pool:
    type: wave
    origin: [-0.2, -0.6]
    size: [1.8, 1.2]
    resolution: [36, 24]
    level: 0.1
    ground: 0
    mask: [[-0.15, -0.55], [1.55, -0.55], [1.55, 0.55], [-0.15, 0.55]]
emitters:
  top:
    module: film
    shape: segment
    a: [0.02, -0.3, 0.995]
    b: [0.02, 0.3, 0.995]
    rate: 0.05
    particle_mass: 0.0001
    velocity: [0.3, 0, -0.12]
    speed_spread: 0.1
output:
  preview: false
