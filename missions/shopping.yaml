mission: shopping
doc: >
  The seed's Section 6: bob, in the lab, asks the robot for something; it finds out what by the
  CORPP policy (coffee, for alice, in her office) and delivers it. The robot carries coffee,
  sandwiches and soda; who may ask comes from dialog/data/people.yaml.
building: default
knowledge:
  holding: [coffee, sandwich, soda]
world:
  people: {bob: l1_lab}
  wants: {bob: {item: coffee, room: l1_101, person: alice}}
tree: ../trees/shopping.yaml
params: {time: morning}
seed: 0
limits: {seconds: 1800}
