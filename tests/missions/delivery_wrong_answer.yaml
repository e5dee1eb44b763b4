mission: delivery_wrong_answer
doc: >
  Coffee for alice, who is not in her office but in l1_102. bob, asked where she is, answers
  wrongly all mission long; the robot finds her not where he said, stops asking him and searches.
building: default
knowledge:
  holding: [coffee]
world:
  people: {alice: l1_102}
  faults: [{kind: person_wrong, at: 0, person: bob}]
tree: ../../trees/deliver.yaml
params: {person: alice, item: coffee}
seed: 5
limits: {seconds: 900}
