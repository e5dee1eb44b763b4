mission: nav2
doc: >
  Nav2's own behaviour tree (navigation2's navigate_to_pose_w_replanning_and_recovery.xml, unchanged)
  drives the robot from the lab to the lounge (113) on our navigation: replanning at 1 Hz, and Nav2's
  recoveries (clear the costmaps, spin, wait, back up) when the way is blocked.
building: default
hal: sim
robots:
  - name: bwibot
    start: {x: 23.0, y: 10.5, theta: 0.0, floor: "1"}   # in the lab of the default building
tree: ../trees/nav2/navigate_to_location.xml
params:
  location: l1_113
seed: 7
rate: 10
limits: {seconds: 300, ticks: 3000}
