mission: figure4_closed_door
doc: >
  The robot believes every door of the Figure 4 building is open, but the lab's west door d4 is
  closed. Sent to the charger in the lab, it finds d4 closed, and goes through d5 instead.
building: ../buildings/figure4.yaml
robots:
  - name: bwibot
    start: {x: 15.0, y: 1.5, theta: 0.0, floor: "1"}
world:
  closed: [d4]
tree: ../../trees/plan_and_execute.yaml
params:
  goal: near(charger)
seed: 2
limits: {seconds: 300}
