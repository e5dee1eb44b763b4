mission: delivery_kidnapped_behind_a_door
doc: >
  Coffee for alice, from the lab. Out in the corridor the robot is carried back into the lab, and
  the lab's corridor door jams shut behind it. It relocalizes in the lab, finds no way out, and
  plans again from where its localization puts it (the lab, not the corridor the knowledge base
  last had): bob, in the lab, finds the door jammed, and eve, in l1_103, opens the lab's other door.
building: default
knowledge:
  holding: [coffee]
world:
  people: {bob: l1_lab, eve: l1_103}
  faults: [kidnap@25:l1_lab, door_jam@46:d1_lab]
tree: ../../trees/deliver.yaml
params: {person: alice, item: coffee}
seed: 0
limits: {seconds: 900}
