mission: mail_collection
doc: >
  Collect everyone's mail in the default building: carol and dan passed theirs to eve, so the
  robot visits alice and bob on the first floor and eve on the second.
building: default
knowledge:
  passto: {carol: eve, dan: eve}
tree: ../trees/collect_mail.yaml
seed: 0
limits: {seconds: 3600}
