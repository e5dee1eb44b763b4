mission: delivery_not_in_office
doc: >
  Coffee for alice, who is not in her office l1_101 but in l1_102. Nobody answers in l1_101, so
  the robot asks her office neighbour bob (in l1_110), who knows only where she usually is; it
  finds his answer stale and searches the rooms until it finds her in l1_102.
building: default
knowledge:
  holding: [coffee]
world:
  people: {alice: l1_102}
tree: ../../trees/deliver.yaml
params: {person: alice, item: coffee}
seed: 5
limits: {seconds: 900}
