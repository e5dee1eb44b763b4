mission: square
doc: >
  The first mission: the simulated robot drives a square on odometry and comes back to
  where it started. Later missions (delivery, patrol, shopping) build on the same runner.
building: default
hal: sim
robots:
  - name: bwibot
    start: {x: 0.0, y: 0.0, theta: 0.0, floor: "1"}
tree: ../trees/square.yaml
params:
  side: 1.5
  laps: 2
seed: 7
rate: 10
limits: {seconds: 300, ticks: 3000}
