mission: ispy
doc: >
  I Spy (Section 8 of the paper): at the table in the I Spy lab, the robot explores four objects
  with its arm (look, grasp, lift, hold, lower, drop, push, press) and plays with ann, who
  describes objects in the words the real players used for the I Spy objects they are made like
  (world.ispy: the dataset's folder). It learns the words from her answers and keeps them.
building: ../world/buildings/ispy_lab.yaml
robots:
  - {name: bwibot, start: {x: 4.0, y: 2.5, theta: 0.0, floor: "1"}}  # at the table
world:
  ispy: data://ispy
  error_rate: 0.0
tree: ../trees/ispy.yaml
params:
  objects: [o1_water_bottle_full, o1_water_bottle_empty, o1_red_water_bottle, o1_soda_can_full]
  rounds: 4
seed: 0
limits: {seconds: 1800}
