tree: drive_side
doc: Drive one side of a polygon and turn at its corner.
params:
  length: {type: float, default: 1.0, doc: metres}
  corner: {type: float, default: 90.0, doc: degrees to turn at the end}
root:
  sequence:
    children:
      - drive: {distance: "${length}", travelled: "{travelled}"}
      - turn: {degrees: "${corner}"}
