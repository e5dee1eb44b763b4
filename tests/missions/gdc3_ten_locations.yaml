mission: gdc3_ten_locations
doc: >
  On the real map of GDC floor 3, from the corridor l3_500, go to ten locations in turn, nine of them
  without a door of their own (the kitchen l3_520, pods, lounges): tests/test_every_location.py.
building: data://utexas_gdc/maps/real/3/3.yaml
robots:
  - name: bwibot
    start: {x: -30.2, y: -4.4, theta: 0.0, floor: "3"}
tree: gdc3_ten_locations_tree.yaml
seed: 0
limits: {seconds: 900}
