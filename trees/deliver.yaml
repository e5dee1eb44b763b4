tree: deliver
doc: >
  Bring an item to a person: plan over the knowledge base and carry the plan out with monitoring,
  asking people where the person is when they are not where expected, asking for closed doors
  to be opened, taking the elevator to other floors; say what it is doing; hand over and confirm.
params:
  person: {type: person, doc: whom to bring the item to}
  item: {type: item, doc: what to bring (one of the building's items; the robot holds it at the start)}
  max_failures: {type: int, default: 4, doc: failures in a row before giving up}
  time_allowed: {type: float, default: 3600.0, doc: seconds of mission time}
  activity_model: {type: str, default: "", doc: "activity model file ('' - the one shipped, none - label nobody)"}
root:
  timeout:
    seconds: "${time_allowed}"
    child:
      parallel:
        policy: one
        children:
          - subtree: {file: mind_people.yaml, params: {model: "${activity_model}"}}
          - sequence:
              children:
                - say: {text: "I am taking the ${item} to ${person}."}
                - execute_plan: {goal: "served(${person},${item})", max_failures: "${max_failures}"}
                - say: {text: "I gave the ${item} to ${person}."}
                - stop: {}
