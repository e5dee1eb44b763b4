mission: delivery_not_in_office
doc: >
  Coffee for alice, who is not in her office l1_101 but in l1_102. Nobody answers in l1_101, so
  the robot asks someone who knows (bob, in l1_110), is told, and replans to l1_102.
building: default
knowledge:
  holding: [coffee]
world:
  people: {alice: l1_102}
tree: ../../trees/deliver.yaml
params: {person: alice, item: coffee}
seed: 5
limits: {seconds: 900}
