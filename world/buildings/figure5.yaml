# The seed's Figure 5 experiment: five rooms, eight doors, four people. carol passed her mail to
# alice and dan passed his to bob, so only alice and bob need visiting. The robot starts at the
# charger in the lab. The corridor wraps round the three offices, so the straight line from the
# lab's doors (on its bottom arm) to alice's door (on its top arm), which the default action costs
# assume, is far shorter than the way the robot must drive: the plans that look cheapest are not.
building: figure5
floors:
  "1":
    rooms:
      lab: {rect: [0, 0, 6, 11]}
      cor: {polygon: [[6, 0], [24, 0], [24, 11], [6, 11], [6, 8.5], [22, 8.5], [22, 3], [6, 3]],
            kind: corridor}
      o1: {rect: [6, 3, 11, 8.5]}
      o2: {rect: [11, 3, 16, 8.5]}
      o3: {rect: [16, 3, 22, 8.5]}
    doors:
      d1: {between: [lab, cor], at: [6, 0.75]}
      d2: {between: [lab, cor], at: [6, 2.25]}
      d3: {between: [o1, cor], at: [7.5, 8.5]}
      d4: {between: [o1, o2], at: [11, 5.75]}
      d5: {between: [o2, cor], at: [15, 3]}
      d6: {between: [o3, cor], at: [19, 8.5]}
      d7: {between: [o2, o3], at: [16, 5.75]}
      d8: {between: [o3, cor], at: [22, 5.75]}
people:
  alice: {office: o1}
  bob: {office: o2}
  carol: {office: o3}
  dan: {office: o3}
charger: {room: lab, at: [2.5, 3.5, 0.0]}
