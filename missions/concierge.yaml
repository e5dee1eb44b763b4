mission: concierge
doc: >
  Understanding a request in natural language (Section 7 of the paper): bob, in his office with
  the robot, types what he wants in his own words; the robot asks what it could not make out,
  confirms, carries the calendar to alice, comes back, asks bob whether that was right and learns
  the words it did not know (the Figure 10 conversation: "calander" and "day planner" mean calendar). The items it
  can bring are the building's; what it learns is kept in the data folder's learned/ (bwi lexicon).
building: default
knowledge:
  holding: [coffee, tea, sandwich, soda, calendar]
robots:
  - {name: bwibot, start: {x: 4.5, y: 4.5, theta: 1.57, floor: "1"}}  # in bob's office, l1_110, by him
    # another building: --start LOCATION (bob's office there), --people FILE (its people and items)
world:
  wants:
    bob:
      item: calendar
      person: alice
      says: ["please bring the calander to alice", "a calander", "a day planner", "calendar"]
tree: ../trees/concierge.yaml
params: {channel: screen}
seed: 0
limits: {seconds: 1800}
