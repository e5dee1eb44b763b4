mission: delivery
doc: >
  Bring ITEM to PERSON (bwi run delivery --set item=coffee --set person=alice). The
  robot starts at the charger with the item in its basket; it finds its way to the person, on
  whatever floor, asking others where they are if they are not where it thought.
building: default
knowledge:
  holding: ["${item}"]
# Which skill carries out each of the planner's actions (these are the defaults, spelled out).
actions:
  approach: approach_door door
  gothrough: go_through_door door
  opendoor: open_door door
  callelevator: call_elevator elevator direction
  changefloor: change_floor location
  askploc: ask_person_location person about
  searchroom: search_room person location
  deliver: hand_over person item
tree: ../trees/deliver.yaml
params:
  person: alice
  item: coffee
seed: 0
limits: {seconds: 3600}
