# The seed's Figure 4 example: three offices and a lab on a corridor; the lab has two doors.
# alice is in o1, bob in o2, carol in o3; nobody knows where dan is; the charger is in lab1.
building: figure4
floors:
  "1":
    rooms:
      cor: {rect: [0, 0, 25, 3], kind: corridor}
      o1: {rect: [0, 3, 5, 8]}
      o2: {rect: [5, 3, 10, 8]}
      o3: {rect: [10, 3, 15, 8]}
      lab1: {rect: [15, 3, 25, 8]}
    doors:
      d1: {between: [o1, cor], at: [2.5, 3]}
      d2: {between: [o2, cor], at: [7.5, 3]}
      d3: {between: [o3, cor], at: [12.5, 3]}
      d4: {between: [lab1, cor], at: [17.0, 3]}
      d5: {between: [lab1, cor], at: [23.0, 3]}
people:
  alice: {office: o1}
  bob: {office: o2}
  carol: {office: o3}
  dan: {office: lab1}
charger: {room: lab1, at: [22.5, 7.0, 0.0]}   # clear of dan, who sits in the middle of the lab
