# The I Spy lab (Thomason et al. 2016): a table with four of the things the arm can explore (made
# like the I Spy objects, hal/sim/tabletop/things.yaml), where the robot plays I Spy with ann, and
# ann's office down the corridor, where the robot brings what she asks for.
building: ispy_lab
floors:
  "1":
    rooms:
      l1_lab: {rect: [0, 0, 8, 6], kind: lab, names: ["ispy lab"]}
      l1_cor: {rect: [8, 0, 11, 12], kind: corridor}
      l1_office: {rect: [0, 6, 8, 12], kind: office, names: ["ann's office"]}
    doors:
      d1_lab: {between: [l1_lab, l1_cor], at: [8, 3]}
      d1_office: {between: [l1_office, l1_cor], at: [8, 9]}
    objects:  # on the table, within the arm's reach of someone standing at (4.0, 2.5)
      o1_water_bottle_full: {at: [4.5, 2.1, 0.0]}
      o1_water_bottle_empty: {at: [4.6, 2.4, 0.0]}
      o1_red_water_bottle: {at: [4.6, 2.7, 0.0]}
      o1_soda_can_full: {at: [4.5, 3.0, 0.0]}
people:
  ann: {office: l1_office, at: l1_lab, full_name: Ann Archer}
charger: {room: l1_lab, at: [1.5, 1.5, 0.0]}
