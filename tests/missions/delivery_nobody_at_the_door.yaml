mission: delivery_nobody_at_the_door
doc: >
  Coffee for alice, from the lab, whose corridor door is shut today with nobody in the lab to open
  it. Asked once and unanswered, the robot goes another way for this errand: by the lab's other
  door (into l1_103, open today though the robot believes it closed).
building: default
knowledge:
  holding: [coffee]
world:
  closed: [d1_lab]
  opened: [d1_103_lab]
tree: ../../trees/deliver.yaml
params: {person: alice, item: coffee}
seed: 0
limits: {seconds: 900}
