tree: gdc3_ten_locations
doc: >
  Ten locations of GDC floor 3 in turn, each by a plan (trees/go_to_location.yaml); all but l3_436
  have no door of their own: the robot drives into them across the open corridors (the planner's enter).
root:
  sequence:
    children:
      - subtree: {file: ../../trees/go_to_location.yaml, name: kitchen, params: {location: l3_520}}
      - subtree: {file: ../../trees/go_to_location.yaml, name: l3_514, params: {location: l3_514}}
      - subtree: {file: ../../trees/go_to_location.yaml, name: l3_518, params: {location: l3_518}}
      - subtree: {file: ../../trees/go_to_location.yaml, name: l3_436, params: {location: l3_436}}
      - subtree: {file: ../../trees/go_to_location.yaml, name: l3_434, params: {location: l3_434}}
      - subtree: {file: ../../trees/go_to_location.yaml, name: l3_424, params: {location: l3_424}}
      - subtree: {file: ../../trees/go_to_location.yaml, name: l3_408, params: {location: l3_408}}
      - subtree: {file: ../../trees/go_to_location.yaml, name: l3_410, params: {location: l3_410}}
      - subtree: {file: ../../trees/go_to_location.yaml, name: l3_406, params: {location: l3_406}}
      - subtree: {file: ../../trees/go_to_location.yaml, name: l3_504, params: {location: l3_504}}
