# The people database CORPP reasons with, deliberately incomplete: who is a professor or a
# student, who has paid or registered (left out where nobody knows), and where each usually is.
# Rooms are the default building's; items are what the robot can bring.
items: [coffee, sandwich, soda]
times: [morning, noon, afternoon]
people:
  alice: {role: prof, paid: true, office: l1_101}
  bob: {role: student, registered: true, office: l1_110}
  carol: {role: prof, office: l2_201}          # paid: unknown
  dan: {role: student, registered: false, office: l2_210}
  eve: {role: student, registered: true, office: l2_lab}
