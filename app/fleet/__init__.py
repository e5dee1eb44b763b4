"""The fifth level of control: several robots and one coordinator, over MQTT 5 (Mosquitto).

- contract.py: the topics and their JSON payloads (versioned, checked on receipt)
- broker.py:   a local Mosquitto with passwords and an ACL (`bwi fleet up`)
- link.py:     one member's connection: last will, subscriptions, checked messages
- board.py:    the coordinator's task board, journalled in SQLite
- auction.py:  who gets a task: the lowest bid of a robot online
- coordinator.py: what the coordinator decides, message by message
- serve.py:    its loop over MQTT (`bwi fleet serve`; `bwi fleet submit`, `bwi fleet status` beside it)
- rounds.py:   its clock in a simulated world (`serve --sim-time`): the world's time, round by round
- bidding.py:  a robot's bid: the cost of the cost-optimal plans for a task's goals from where it is
- agent.py:    one robot (`bwi fleet robot`): bids, runs the missions it is given, reports, publishes its state
- sim.py:      several robots in one simulated world (`bwi fleet sim`); peers.py: what a robot heard of the
               others' states; giving_way.py: whom it makes room for, from those; waits.py: what robots lose
               to each other there (a measurement, from the simulator's truth)

Imports of app: `app.view` (the fleet's page), `app.run` (the missions its robots run) and `app.trees`;
only cli builds on it.
"""
