mission: figure4_mail
doc: The seed's Figure 4 building; collect alice's and carol's mail, starting in the corridor.
building: ../buildings/figure4.yaml
robots:
  - name: bwibot
    start: {x: 4.0, y: 1.5, theta: 0.0, floor: "1"}
knowledge:
  unknown: [dan]
tree: ../../trees/plan_and_execute.yaml
params:
  goal: mailcollected(alice) and mailcollected(carol)
seed: 1
limits: {seconds: 900}
