mission: fetch
doc: >
  "Bring me the full red bottle": ann, in her office, wants the object on the I Spy table that her
  words fit best. The robot judges the words by what I Spy games taught it (run missions/ispy.yaml
  first, with the same data folder; words it was never taught get "I don't know that word yet"),
  grasps and lifts the object, brings it to her and hands it over.
building: ../world/buildings/ispy_lab.yaml
robots:
  - {name: bwibot, start: {x: 4.0, y: 2.5, theta: 0.0, floor: "1"}}  # at the table
world:
  people: {ann: l1_office}
tree: ../trees/fetch.yaml
params:
  objects: [o1_water_bottle_full, o1_water_bottle_empty, o1_red_water_bottle, o1_soda_can_full]
  request: bring me the full red bottle
  person: ann
  place: l1_office
seed: 0
limits: {seconds: 1800}
