# A corridor with two offices, and an island: a corridor and a room that no door, corridor or
# elevator joins to the rest (as a map can have, a wing drawn apart). The charger is in office a.
building: island
floors:
  "1":
    rooms:
      cor: {rect: [0, 0, 12, 3], kind: corridor}
      a: {rect: [0, 3, 6, 7], kind: office}
      b: {rect: [6, 3, 12, 7], kind: office}
      isle: {rect: [16, 0, 24, 3], kind: corridor}
      c: {rect: [16, 3, 24, 7], kind: office}
    doors:
      da: {between: [a, cor], at: [3, 3]}
      db: {between: [b, cor], at: [9, 3]}
      dc: {between: [c, isle], at: [20, 3]}
charger: {room: a, at: [1.5, 5.0, 0.0]}
