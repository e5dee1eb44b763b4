mission: delivery_door_jammed
doc: >
  Coffee for alice, from the lab. The lab's door to the corridor jams shut at the start: bob, in
  the lab, tries it and cannot open it, so the robot leaves by the lab's other door (into l1_103,
  open today though the robot believes it closed) and goes round.
building: default
knowledge:
  holding: [coffee]
world:
  people: {bob: l1_lab}
  opened: [d1_103_lab]
  faults: [door_jam@0:d1_lab]
tree: ../../trees/deliver.yaml
params: {person: alice, item: coffee}
seed: 0
limits: {seconds: 900}
