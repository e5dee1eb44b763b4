tree: square
doc: Drive a square of a given side, a number of times, announcing each lap; give up after a time.
params:
  side: {type: float, default: 1.0, doc: side length in metres}
  laps: {type: int, default: 1, doc: how many times round}
  time_allowed: {type: float, default: 120.0, doc: seconds of mission time for all laps}
root:
  timeout:
    seconds: "${time_allowed}"
    child:
      sequence:
        children:
          - log: {message: "driving ${laps} lap(s) of a ${side} m square"}
          - repeat:
              name: laps
              times: "${laps}"
              child:
                sequence:
                  name: lap
                  children:
                    - subtree: {file: drive_side.yaml, name: side_a, params: {length: "${side}"}}
                    - subtree: {file: drive_side.yaml, name: side_b, params: {length: "${side}"}}
                    - subtree: {file: drive_side.yaml, name: side_c, params: {length: "${side}"}}
                    - subtree: {file: drive_side.yaml, name: side_d, params: {length: "${side}"}}
          - stop: {}
          - log: {message: "back at the start"}
