# A scene for the example plugin: a drizzle of drops from a disk 1 m up,
# pushed sideways by wind, draining where they reach the floor at z = 0.
#   fountain-engine --plugins build scene.yaml --frames 10 --out /tmp/drip
fountain: 1
simulation:
  dt: 0.005            # s
  frame_rate: 20       # 1/s, 10 steps per frame
  duration: 2          # s
  seed: 3
  bounds: {min: [-5, -5, -1], max: [5, 5, 5]}
modules:
  drops:
    type: drip         # the type the plugin registers
    drag: 2.0          # 1/s: terminal speed |g| / k = 4.9 m/s
    wind: [1.5, 0, 0]  # m/s
    floor: 0           # m
    turbulence: 0.3    # m/s^0.5
emitters:
  cloud:
    module: drops
    shape: disk
    center: [0, 0, 1]
    normal: [0, 0, 1]
    radius: 0.5
    rate: 0.5            # kg/s
    particle_mass: 1e-4  # kg: 5000 drops per second
    velocity: [0, 0, -2] # m/s: the first drops reach the floor after ~0.35 s
    speed_spread: 0.2
output:
  preview: false
