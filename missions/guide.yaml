mission: guide
doc: >
  One robot's part in guiding a visitor (issue 45; the fleet's coordinator plans who stands where:
  app.fleet.guidance): go to a decision point of the visitor's way, show an arrow and the way on the
  screen, and say it when the visitor comes near; then the robot goes back to its task. Here dan,
  walking in the corridor, is the visitor shown the way to the lab.
building: default
world:
  people:
    dan: l1_cor
tree: ../trees/guide_point.yaml
params:
  point: l1_cor
  arrow: "→ l1_lab: right, down the corridor"
  direction: "l1_lab: right, down the corridor"
  near: 3.0
seed: 0
limits: {seconds: 600}
