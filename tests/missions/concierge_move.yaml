mission: concierge_move
doc: >
  Moving an item between rooms, asked in words: bob, in his office with the robot, asks it to take
  the tea from the kitchen to alice's office. There are two kitchens, so the robot asks which (the
  one on floor 1), confirms, goes to the kitchen, where carol puts the tea in its basket, carries it
  to alice's office, where alice takes it out and leaves it, comes back and asks bob whether that
  was right. The robot carries nothing at the start.
building: default
robots:
  - {name: bwibot, start: {x: 4.5, y: 4.5, theta: 1.57, floor: "1"}}  # in bob's office, l1_110, by him
world:
  people: {carol: l1_kitchen}
  wants:
    bob:
      item: tea
      from: l1_kitchen
      room: l1_101
      says: ["please take the tea from the kitchen to alice's office", "the one on floor 1"]
tree: ../../trees/concierge.yaml
params: {channel: screen, lexicon: none}
seed: 0
limits: {seconds: 1800}
