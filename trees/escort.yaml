tree: escort
doc: >
  Escort a visitor: go to where they wait, ask them to follow, lead them to the room they asked
  for (at the robot's pace, slower than theirs), say they are there (and, for the fleet, that the
  visitor arrived: a `visitor` event).
params:
  meet: {type: location, doc: where the visitor waits}
  to: {type: location, doc: the room they asked for}
  visitor: {type: str, default: "", doc: "the visitor's name, as the fleet knows them"}
  max_failures: {type: int, default: 3, doc: failures in a row on the way before giving up}
root:
  sequence:
    children:
      - execute_plan: {name: to_the_visitor, goal: "loc(${meet})", max_failures: "${max_failures}"}
      - say: {text: "Please follow me to ${to}"}
      - execute_plan: {name: with_the_visitor, goal: "loc(${to})", max_failures: "${max_failures}"}
      - say: {text: "Here is ${to}"}
      - visitor_arrived: {visitor: "${visitor}", room: "${to}"}
