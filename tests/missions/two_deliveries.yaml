mission: two_deliveries
doc: >
  Coffee for alice and a book for bob, in one plan: the crash-and-resume test kills it between the
  two hand-overs, and during one (tests/test_resume.py).
building: default
knowledge:
  holding: [coffee, book]
tree: two_deliveries_tree.yaml
seed: 3
limits: {seconds: 900}
