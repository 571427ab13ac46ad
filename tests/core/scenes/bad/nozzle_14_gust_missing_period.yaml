# expect: 4:37: simulation.wind.gust: missing required key 'period'
fountain: 1
simulation:
  wind: {velocity: [1, 0, 0], gust: {amplitude: 1, scale: 2}}
modules:
  air: {type: test_ballistic}
