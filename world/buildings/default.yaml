# The default building of bwibots: two floors of offices on a corridor, an elevator, a lab
# with the charger, a kitchen and a lounge on each floor, its people and what the robot can bring.
# Compact format (see world/compact.py). Floors share one frame.
building: bwi_default
resolution: 0.05
wall: 0.2
floor_height: 5.0
floors:
  "1":
    rooms:
      l1_cor: {rect: [0, 6, 36, 9], kind: corridor}
      l1_101: {rect: [0, 9, 7, 15], kind: office, names: ["101"]}
      l1_102: {rect: [7, 9, 14, 15], kind: office, names: ["102"]}
      l1_103: {rect: [14, 9, 21, 15], kind: office, names: ["103"]}
      l1_lab: {rect: [21, 9, 29, 15], kind: lab, names: ["robotics lab"]}
      l1_104: {rect: [29, 9, 36, 15], kind: office, names: ["104"]}
      l1_110: {rect: [0, 0, 7, 6], kind: office, names: ["110"]}
      l1_111: {rect: [7, 0, 14, 6], kind: office, names: ["111"]}
      l1_112: {rect: [14, 0, 21, 6], kind: conference room, names: ["112", "meeting room"]}
      l1_kitchen: {rect: [24, 0, 30, 6], kind: kitchen}
      l1_113: {rect: [30, 0, 36, 6], kind: lounge, names: ["113"]}
      l1_elev_east: {rect: [21, 3, 24, 6], kind: elevator}
    doors:
      d1_101: {between: [l1_101, l1_cor], at: [3.5, 9]}
      d1_102: {between: [l1_102, l1_cor], at: [10.5, 9]}
      d1_103: {between: [l1_103, l1_cor], at: [17.5, 9]}
      d1_lab: {between: [l1_lab, l1_cor], at: [25.0, 9]}
      d1_104: {between: [l1_104, l1_cor], at: [32.5, 9]}
      d1_110: {between: [l1_110, l1_cor], at: [3.5, 6]}
      d1_111: {between: [l1_111, l1_cor], at: [10.5, 6]}
      d1_112: {between: [l1_112, l1_cor], at: [17.5, 6]}
      d1_kitchen: {between: [l1_kitchen, l1_cor], at: [27.0, 6], width: 1.6, leaf: false}
      d1_113: {between: [l1_113, l1_cor], at: [33.0, 6]}
      d1_103_lab: {between: [l1_103, l1_lab], at: [21, 12], open: false}
      d1_elev_east: {between: [l1_elev_east, l1_cor], at: [22.5, 6], width: 1.2, open: false}
    objects:
      o1_printer: {at: [12.0, 7.5, 1.5708]}
      o1_coffee_machine: {at: [27.0, 1.0, -1.5708]}
      o1_couch: {at: [26.0, 14.0, -1.5708]}
  "2":
    rooms:
      l2_cor: {rect: [0, 6, 36, 9], kind: corridor}
      l2_201: {rect: [0, 9, 7, 15], kind: office, names: ["201"]}
      l2_202: {rect: [7, 9, 14, 15], kind: office, names: ["202"]}
      l2_203: {rect: [14, 9, 21, 15], kind: office, names: ["203"]}
      l2_lab: {rect: [21, 9, 29, 15], kind: lab, names: ["learning lab"]}
      l2_204: {rect: [29, 9, 36, 15], kind: office, names: ["204"]}
      l2_210: {rect: [0, 0, 7, 6], kind: office, names: ["210"]}
      l2_211: {rect: [7, 0, 14, 6], kind: office, names: ["211"]}
      l2_212: {rect: [14, 0, 21, 6], kind: office, names: ["212"]}
      l2_kitchen: {rect: [24, 0, 30, 6], kind: kitchen}
      l2_213: {rect: [30, 0, 36, 6], kind: lounge, names: ["213"]}
      l2_elev_east: {rect: [21, 3, 24, 6], kind: elevator}
    doors:
      d2_201: {between: [l2_201, l2_cor], at: [3.5, 9], open: false}
      d2_202: {between: [l2_202, l2_cor], at: [10.5, 9]}
      d2_203: {between: [l2_203, l2_cor], at: [17.5, 9]}
      d2_lab: {between: [l2_lab, l2_cor], at: [25.0, 9]}
      d2_204: {between: [l2_204, l2_cor], at: [32.5, 9]}
      d2_210: {between: [l2_210, l2_cor], at: [3.5, 6]}
      d2_211: {between: [l2_211, l2_cor], at: [10.5, 6]}
      d2_212: {between: [l2_212, l2_cor], at: [17.5, 6]}
      d2_kitchen: {between: [l2_kitchen, l2_cor], at: [27.0, 6], width: 1.6, leaf: false}
      d2_213: {between: [l2_213, l2_cor], at: [33.0, 6]}
      d2_203_lab: {between: [l2_203, l2_lab], at: [21, 12]}
      d2_elev_east: {between: [l2_elev_east, l2_cor], at: [22.5, 6], width: 1.2, open: false}
    objects:
      o2_printer: {at: [30.0, 7.5, 1.5708]}
      o2_whiteboard: {at: [25.0, 14.2, 1.5708]}
      o2_fridge: {at: [29.2, 3.0, 0.0]}
elevators:
  elev_east:
    "1": {room: l1_elev_east, door: d1_elev_east}
    "2": {room: l2_elev_east, door: d2_elev_east}
people:
  alice: {office: l1_101, full_name: Alice Adams}
  bob: {office: l1_110, full_name: Robert Brown, nicknames: [Bob, Rob]}
  carol: {office: l2_201, full_name: Carol Chen, title: the secretary}
  dan: {office: l2_210, at: l2_cor, route: [l2_cor, l2_lab, l2_cor, l2_210], full_name: Daniel Diaz, nicknames: [Dan]}
  eve: {office: l2_lab, full_name: Eve Evans, title: the lab manager}
items:   # what the robot can bring, and other words for them
  coffee: {aliases: [java]}
  tea:
  sandwich:
  soda: {aliases: [pop]}
  calendar:
charger: {room: l1_lab, at: [27.0, 11.0, 0.0]}
