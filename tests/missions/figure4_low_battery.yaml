mission: figure4_low_battery
doc: >
  Collect alice's and carol's mail with the battery at 3%: too little for the six moves it takes,
  so the robot first goes to the charger in the lab and recharges.
building: ../buildings/figure4.yaml
robots:
  - name: bwibot
    start: {x: 15.0, y: 1.5, theta: 0.0, floor: "1"}
knowledge:
  battery: 3
world:
  battery: 3
tree: ../../trees/plan_and_execute.yaml
params:
  goal: mailcollected(alice) and mailcollected(carol)
seed: 3
limits: {seconds: 900}
