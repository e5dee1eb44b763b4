tree: shopping
doc: >
  Take a shopping request from the person in front of the robot: ask and confirm by the CORPP
  policy until the request <item, room, person> is known, then deliver it (the robot carries the
  items in its basket) by plan, with monitoring and replanning.
params:
  time: {type: str, default: morning, doc: the time of day (the prior depends on it)}
  penalty: {type: float, default: 60.0, doc: the cost of a wrong delivery to the dialog policy}
  policies: {type: str, default: "", doc: "where solved dialog policies are kept ('' - the data folder's policies/)"}
  time_allowed: {type: float, default: 3600.0, doc: seconds of mission time}
root:
  timeout:
    seconds: "${time_allowed}"
    child:
      sequence:
        children:
          - say: {text: "Hello! What can I bring, and to whom?"}
          - identify_request: {time: "${time}", penalty: "${penalty}", policies: "${policies}", item: "{item}",
                               room: "{room}",
                               person: "{person}", goal: "{goal}", questions: "{questions}"}
          - say: {text: "Thank you. I am on my way."}
          - execute_plan: {goal: "{goal}", max_failures: 4}
          - say: {text: "Here you are. Enjoy!"}
          - stop: {}
