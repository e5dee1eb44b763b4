mission: patrol_an_hour
doc: >
  A simulated hour of patrolling four doors of the default building's first floor, standing
  watch five minutes at each. The battery starts at 40% and runs low on the way: the robot
  recharges at the charger and goes on.
building: default
world:
  battery: 40
tree: ../../trees/patrol.yaml
params:
  targets: [d1_110, d1_101, d1_111, d1_102]
  rounds: 0
  for_seconds: 3600
  dwell: 300
seed: 6
limits: {seconds: 5400}
