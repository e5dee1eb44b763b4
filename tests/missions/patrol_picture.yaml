mission: patrol_picture
doc: >
  A patrol to one door of the default building. Four seconds in, someone steps in front of the
  robot and takes its picture; the robot tells what they are doing and holds still for it.
building: default
world:
  activities:
    scenes: [{at: 4, kind: take_picture}]
tree: ../../trees/patrol.yaml
params:
  targets: [d1_110]
seed: 1
limits: {seconds: 300}
