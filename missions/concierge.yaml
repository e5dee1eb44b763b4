mission: concierge
doc: >
  Understanding a request in natural language (Section 7 of the paper): bob, in the lab, types
  what he wants in his own words; the robot asks what it could not make out, confirms, carries
  the calendar to alice, asks bob whether that was right and learns the words it did not know
  (here the Figure 10 conversation: "calander" and "day planner" mean calendar). The items it
  can bring are the building's; what it learns is kept in the data folder's learned/ (bwi lexicon).
building: default
knowledge:
  holding: [coffee, tea, sandwich, soda, calendar]
world:
  people: {bob: l1_lab}
  wants:
    bob:
      item: calendar
      person: alice
      says: ["please bring the calander to alice", "a calander", "a day planner", "calendar"]
tree: ../trees/concierge.yaml
params: {channel: screen}
seed: 0
limits: {seconds: 1800}
