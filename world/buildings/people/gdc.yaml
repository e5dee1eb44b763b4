# People and items for the real map of GDC floor 3 (data://utexas_gdc/maps/real/3/3.yaml), which
# names rooms but no one in them: a people file as world/people_file.py reads it. The people are
# made up (their offices are real rooms of the map); the charger is in the robots' lab, 3.414b.
#   bwi world info data://utexas_gdc/maps/real/3/3.yaml --people world/buildings/people/gdc.yaml
people:
  alice: {office: l3_508, full_name: Alice Adams, title: the lab manager}
  bob: {office: l3_510, full_name: 'Robert "Bob" Brown'}
  carol: {office: l3_512, full_name: Carol Chen, title: the secretary}
  dan: {office: l3_420, full_name: Dr. Daniel Diaz}
  eve: {office: l3_430, full_name: Eve Evans}
items:
  coffee: {aliases: [java, a coffee]}
  tea: {aliases: [a tea]}
  soda: {aliases: [pop, a soda, a coke]}
charger: {room: l3_414b, at: [-35.8, -8.0, 0.0]}
