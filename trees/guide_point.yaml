tree: guide_point
doc: >
  Stand where a visitor's way forks and show them on: go to the decision point, show the arrow and
  the words on the screen, wait (up to wait_for seconds) until someone comes within `near` metres,
  say the way, then done (the fleet sends the robot back to its task).
params:
  point: {type: location, doc: "the decision point (a corridor junction, an elevator lobby)"}
  arrow: {type: str, doc: "what the screen shows: an arrow and the words, like '← l3_516: left'"}
  direction: {type: str, doc: what the robot says when the visitor comes near}
  wait_for: {type: float, default: 120.0, doc: seconds of mission time to wait for the visitor}
  near: {type: float, default: 3.0, doc: metres from the robot at which the visitor counts as near}
  max_failures: {type: int, default: 3, doc: failures in a row on the way before giving up}
root:
  sequence:
    children:
      - execute_plan: {goal: "loc(${point})", max_failures: "${max_failures}"}
      - show: {text: "${arrow}"}
      - force_success:  # the visitor came near, or the wait is over: the way is said either way
          child:
            timeout:
              seconds: "${wait_for}"
              child:
                retry:
                  times: -1
                  child:
                    sequence:
                      name: look_for_the_visitor
                      children:
                        - wait: {seconds: 0.5}
                        - detect_person: {within: "${near}"}
      - say: {text: "${direction}"}
