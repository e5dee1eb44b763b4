tree: learn_and_execute
doc: >
  Carry out a goal along the partial policy of all plans within a bound of the cheapest, choosing
  each action by values learned (SARSA(lambda)) from how long actions really took; one run is
  one learning episode, and the values carry over to the next run through the values folder.
params:
  goal: {type: goal, doc: "fluents, e.g. mailcollected(alice) and mailcollected(bob)"}
  values: {type: str, default: "", doc: "folder for the learned values ('' - the data folder's values/, see bwi data)"}
  bound: {type: float, default: 1.5, doc: plans up to this many times the cheapest estimate}
  epsilon: {type: float, default: 0.2, doc: how often to explore another action}
  time_allowed: {type: float, default: 1800.0, doc: seconds of mission time}
root:
  timeout:
    seconds: "${time_allowed}"
    child:
      sequence:
        children:
          - execute_learning: {goal: "${goal}", values: "${values}", bound: "${bound}", epsilon: "${epsilon}",
                               chosen: "{chosen}"}
          - stop: {}
