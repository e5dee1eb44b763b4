mission: delivery_door_found_closed
doc: >
  Coffee for alice, whose door d1_101 the robot believes open; it is closed. The robot finds it
  closed, replans, and asks for it to be opened (alice, inside, opens it).
building: default
knowledge:
  holding: [coffee]
world:
  closed: [d1_101]
tree: ../../trees/deliver.yaml
params: {person: alice, item: coffee}
seed: 4
limits: {seconds: 900}
