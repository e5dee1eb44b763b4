# The setting of the HAL contract tests: a corridor with a robot in it, ann next to it, a
# closed lab door in sight, an office door out of sight, a mug within reach, and an elevator.
building: contract_lab
floors:
  "1":
    rooms:
      l1_cor: {rect: [0, 4, 20, 7], kind: corridor}
      l1_office: {rect: [0, 7, 6, 12]}
      l1_lab: {rect: [6, 7, 12, 12]}
      l1_store: {rect: [0, 0, 6, 4]}
      l1_elev: {rect: [14, 1, 17, 4], kind: elevator}
    doors:
      d1_office: {between: [l1_office, l1_cor], at: [3, 7]}
      d1_lab: {between: [l1_lab, l1_cor], at: [9, 7], open: false}
      d1_store: {between: [l1_store, l1_cor], at: [3, 4]}
      d1_elev: {between: [l1_elev, l1_cor], at: [15.5, 4], width: 1.2}
    objects:
      o1_mug: {at: [9.6, 5.0, 0.0]}
      o1_crate: {at: [18.0, 6.0, 0.0]}
  "2":
    rooms:
      l2_cor: {rect: [0, 4, 20, 7], kind: corridor}
      l2_elev: {rect: [14, 1, 17, 4], kind: elevator}
    doors:
      d2_elev: {between: [l2_elev, l2_cor], at: [15.5, 4], width: 1.2}
elevators:
  elev: {"1": {room: l1_elev, door: d1_elev}, "2": {room: l2_elev, door: d2_elev}}
people:
  ann: {office: l1_office, at: l1_cor}
