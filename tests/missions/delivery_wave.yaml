mission: delivery_wave
doc: >
  Coffee for alice. On the way someone in front of the robot waves at it, and later someone steps
  into its way: it greets the one and waits for the other, and delivers the coffee.
building: default
knowledge:
  holding: [coffee]
world:
  activities:
    scenes: [{at: 10, kind: wave}, {at: 18, kind: block}]
tree: ../../trees/deliver.yaml
params:
  person: alice
  item: coffee
seed: 3
limits: {seconds: 600}
