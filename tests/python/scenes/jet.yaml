# A spray jet falling into a small pool (Python tests: spray + wave).
fountain: 1
simulation:
  dt: 0.005
  frame_rate: 20
  duration: 1
  gravity: [0, 0, -9.81]
  seed: 3
  bounds: {min: [-1, -1, -0.5], max: [1, 1, 2]}
modules:
  spray:
    type: spray
  pool:
    type: wave
    origin: [-0.5, -0.5]
    size: [1.0, 1.0]
    resolution: [40, 30]
    level: 0.1
    ground: 0
    mask: [[-0.45, -0.45], [0.45, -0.45], [0.45, 0.45], [-0.45, 0.45]]
    damping_rate: 10.26             # 1/s (5% of the flow per 5 ms step)
emitters:
  jet:
    module: spray
    shape: disk
    center: [0, 0, 0.6]
    radius: 0.02
    rate: 0.2
    particle_mass: 0.0005
    velocity: [0.3, 0, 0.5]
    speed_spread: 0.1
output:
  preview: false
