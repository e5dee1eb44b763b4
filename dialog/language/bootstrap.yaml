# The parser's bootstrap: 20 command/goal pairs on the default building (Thomason et al. 2015
# bootstrapped theirs with a small hand-made set as well). Pairs naming what a building does not
# have are left out there. Training conversations teach the rest.
- {text: "bring coffee to alice", goal: {action: bring, item: coffee, person: alice}}
- {text: "bring bob a sandwich", goal: {action: bring, item: sandwich, person: bob}}
- {text: "bring the tea to carol", goal: {action: bring, item: tea, person: carol}}
- {text: "please bring some soda to dan", goal: {action: bring, item: soda, person: dan}}
- {text: "bring a calendar to eve", goal: {action: bring, item: calendar, person: eve}}
- {text: "bring java to robert brown", goal: {action: bring, item: coffee, person: bob}}
- {text: "bring coffee to the secretary", goal: {action: bring, item: coffee, person: carol}}
- {text: "bring pop for alice adams", goal: {action: bring, item: soda, person: alice}}
- {text: "bring tea to the lab manager", goal: {action: bring, item: tea, person: eve}}
- {text: "bring daniel diaz a coffee", goal: {action: bring, item: coffee, person: dan}}
- {text: "go to alice's office", goal: {action: walk, location: l1_101}}
- {text: "go to bob's office", goal: {action: walk, location: l1_110}}
- {text: "walk to the robotics lab", goal: {action: walk, location: l1_lab}}
- {text: "go to room 202", goal: {action: walk, location: l2_202}}
- {text: "go to office 103", goal: {action: walk, location: l1_103}}
- {text: "go to the meeting room", goal: {action: walk, location: l1_112}}
- {text: "go to the kitchen on the second floor", goal: {action: walk, location: l2_kitchen}}
- {text: "go to the learning lab", goal: {action: walk, location: l2_lab}}
- {text: "please go to carol's office", goal: {action: walk, location: l2_201}}
- {text: "walk to 113", goal: {action: walk, location: l1_113}}
