tree: guide_point
doc: >
  Stand where a visitor's way forks and show them on: go to the decision point, show the arrow and
  the words on the screen, wait (up to wait_for seconds) until someone comes within `near` metres,
  say the way, then watch which way they go (up to watch_for seconds) and say it for the fleet
  (a `visitor` event: passed, wrong_turn or arrived; the coordinator re-plans a wrong turn),
  then done (the fleet sends the robot back to its task).
params:
  point: {type: location, doc: "the decision point (a corridor junction, an elevator lobby)"}
  arrow: {type: str, doc: "what the screen shows: an arrow and the words, like '← l3_516: left'"}
  direction: {type: str, doc: what the robot says when the visitor comes near}
  wait_for: {type: float, default: 120.0, doc: seconds of mission time to wait for the visitor}
  near: {type: float, default: 3.0, doc: metres from the robot at which the visitor counts as near}
  visitor: {type: str, default: "", doc: "the visitor's name, as the fleet knows them"}
  toward: {type: str, default: "", doc: the way shown (the next location of the visitor's way)}
  destination: {type: str, default: "", doc: "the room the visitor asked for"}
  watch_for: {type: float, default: 60.0, doc: seconds of mission time to watch which way the visitor goes}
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
      - force_success:  # gone out of sight the way they came: nothing to tell
          child:
            timeout:
              seconds: "${watch_for}"
              child:
                watch_visitor: {visitor: "${visitor}", point: "${point}", toward: "${toward}",
                                destination: "${destination}", near: "${near}"}
