tree: go_to_location
doc: Go to a location anywhere in the building, by a plan (doors, elevators, asking for help on the way).
params:
  location: {type: location, doc: the location's name}
  max_failures: {type: int, default: 3, doc: failures in a row before giving up}
root:
  execute_plan: {goal: "loc(${location})", max_failures: "${max_failures}"}
