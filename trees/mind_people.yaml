tree: mind_people
doc: >
  Watch the people in front of the robot and act on what they do (Section 9 of the paper): hold
  still while someone takes its picture, wait for someone standing in its way, greet someone who
  waves or comes up to it. Runs beside a task (patrol, delivery) and never ends by itself.
params:
  model: {type: str, default: "", doc: activity model file (empty - the one shipped)}
  picture_pause: {type: float, default: 5.0, doc: seconds to hold still for a picture}
  yield_for: {type: float, default: 4.0, doc: seconds to wait for someone in the way}
root:
  parallel:
    policy: all
    children:
      - watch_people: {model: "${model}", activity: "{activity}", person: "{activity_person}"}
      - react_to_people: {activity: "{activity}", person: "{activity_person}", picture_pause: "${picture_pause}",
                          yield_for: "${yield_for}"}
