tree: patrol
doc: >
  Visit a list of doors or locations round after round (with no list: every door of the building),
  recharging when the battery runs low, and note the people seen at each stop. The stops go in the
  shortest round by the planner's costs (order - listed keeps the order given); a round driven more
  than once ends where it began. Doors or places the map has no way to are named with the reason and
  make the patrol partial (reachable_only - true if that is what was asked). With return_to the robot
  goes there (the charger) when the patrol is over, and the round is planned to end there.
params:
  targets: {type: places, default: [], doc: doors or locations to visit (empty - every door)}
  rounds: {type: int, default: 1, doc: times round the list (0 - until for_seconds)}
  for_seconds: {type: float, default: 0.0, doc: patrol this long (0 - no limit)}
  dwell: {type: float, default: 0.0, doc: seconds to stand and watch at each stop}
  low_battery: {type: float, default: 25.0, doc: recharge below this percent}
  order: {type: str, default: route, doc: "route - the shortest round by the planner's costs; listed - as listed (every door - the map's order)"}
  reachable_only: {type: bool, default: false, doc: "true - doors or places the map has no way to are left out (still named), not a shortfall"}
  return_to: {type: str, default: "", doc: "where to go when the patrol is over (charger, a location or a door; '' - stay at the last stop)"}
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
                       low_battery: "${low_battery}", order: "${order}", reachable_only: "${reachable_only}",
                       return_to: "${return_to}", visits: "{visits}", people_seen: "{people_seen}"}
            - say: {text: "Patrol done."}
            - stop: {}
