tree: plan_and_execute
doc: >
  Plan for a goal over the knowledge base, then carry the plan out action by action, taking in
  what the robot observes, replanning when the rest of the plan no longer reaches the goal.
params:
  goal: {type: goal, doc: "fluents, e.g. mailcollected(alice) and mailcollected(bob)"}
  max_failures: {type: int, default: 3, doc: failures in a row before giving up}
  time_allowed: {type: float, default: 1800.0, doc: seconds of mission time}
root:
  timeout:
    seconds: "${time_allowed}"
    child:
      sequence:
        children:
          - plan: {goal: "${goal}", plan: "{plan}"}
          - execute_plan: {goal: "${goal}", plan: "{plan}", max_failures: "${max_failures}"}
          - stop: {}
