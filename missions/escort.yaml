mission: escort
doc: >
  One robot escorts a visitor (issue 45, the alternative to robots standing along the way; the
  fleet's coordinator picks the robot: app.fleet.guidance.plan_escort): it goes to where the visitor
  waits, asks them to follow, and leads them to the room they asked for.
building: default
tree: ../trees/escort.yaml
params:
  meet: l1_cor
  to: l1_lab
seed: 0
limits: {seconds: 600}
