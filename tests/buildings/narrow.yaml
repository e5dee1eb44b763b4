# Two rooms joined by a corridor one robot wide (north) and by a wide hall (south): robots sent
# head-on through the narrow one must take turns, or one goes round by the hall.
building: narrow
floors:
  "1":
    rooms:
      west: {rect: [0, 0, 6, 8], kind: office}
      east: {rect: [9, 0, 15, 8], kind: office}
      lane: {rect: [6, 5.8, 9, 7.0], kind: corridor}
      hall: {rect: [6, 0, 9, 3], kind: corridor}
    doors:
      d_lane_west: {between: [west, lane], at: [6, 6.4], width: 0.9, leaf: false}
      d_lane_east: {between: [lane, east], at: [9, 6.4], width: 0.9, leaf: false}
      d_hall_west: {between: [west, hall], at: [6, 1.5], width: 1.6, leaf: false}
      d_hall_east: {between: [hall, east], at: [9, 1.5], width: 1.6, leaf: false}
charger: {room: west, at: [1.5, 4.0, 0.0]}
