mission: square
doc: >
  The first mission: the simulated robot drives a square on odometry and comes back to
  where it started. Later missions (delivery, patrol, shopping) build on the same runner.
building: default
hal: sim
robots:
  - name: bwibot
    start: {x: 23.0, y: 10.5, theta: 0.0, floor: "1"}   # in the lab of the default building
tree: ../trees/square.yaml
params:
  side: 1.5
  laps: 2
seed: 7
rate: 10
limits: {seconds: 300, ticks: 3000}
