tree: patrol
doc: >
  Visit a list of doors or locations round after round (with no list: every door of the building),
  recharging when the battery runs low, and note the people seen at each stop.
params:
  targets: {type: places, default: [], doc: doors or locations to visit (empty - every door)}
  rounds: {type: int, default: 1, doc: times round the list (0 - until for_seconds)}
  for_seconds: {type: float, default: 0.0, doc: patrol this long (0 - no limit)}
  dwell: {type: float, default: 0.0, doc: seconds to stand and watch at each stop}
  low_battery: {type: float, default: 25.0, doc: recharge below this percent}
  activity_model: {type: str, default: "", doc: "activity model file ('' - the one shipped, none - label nobody)"}
root:
  parallel:
    policy: one
    children:
      - subtree: {file: mind_people.yaml, params: {model: "${activity_model}"}}
      - sequence:
          children:
            - say: {text: "Starting my patrol."}
            - patrol: {targets: "${targets}", rounds: "${rounds}", for_seconds: "${for_seconds}", dwell: "${dwell}",
                       low_battery: "${low_battery}", visits: "{visits}", people_seen: "{people_seen}"}
            - say: {text: "Patrol done."}
            - stop: {}
