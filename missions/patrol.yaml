mission: patrol
doc: >
  Patrol the doors of the building once (--set rounds=N for more, rounds=0 with for_seconds=S to
  patrol for a time); recharge when the battery runs low; note the people seen. With no targets
  it patrols every door of whatever building it runs in (--building PATH works with any BWI map).
building: default
tree: ../trees/patrol.yaml
params:
  rounds: 1
seed: 0
limits: {seconds: 14400}
