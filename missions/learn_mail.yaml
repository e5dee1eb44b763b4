mission: learn_mail
doc: >
  The seed's Figure 5 experiment, one episode per run: collect everyone's mail in a building of five
  rooms and eight doors, where carol passed her mail to alice and dan passed his to bob, so only
  alice and bob need visiting. The robot learns which of the near-optimal plans is really fastest;
  run it again and it goes on learning from the values it saved (bench/learning.py runs episodes).
building: ../world/buildings/figure5.yaml
knowledge:
  passto: {carol: alice, dan: bob}
tree: ../trees/learn_and_execute.yaml
params:
  goal: mailcollected(alice) and mailcollected(bob) and mailcollected(carol) and mailcollected(dan)
seed: 0
limits: {seconds: 900}
