mission: delivery
doc: >
  Bring ITEM to PERSON (bwi run missions/delivery.yaml --set item=coffee --set person=alice). The
  robot starts at the charger with the item in its basket; it finds its way to the person, on
  whatever floor, asking others where they are if they are not where it thought.
building: default
knowledge:
  holding: ["${item}"]
tree: ../trees/deliver.yaml
params:
  person: alice
  item: coffee
seed: 0
limits: {seconds: 3600}
