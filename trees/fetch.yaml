tree: fetch
doc: >
  Bring a person the object on the table that the words of their request fit best ("the full red
  bottle"), by what I Spy games taught: pick it, grasp and lift it, take it to the person and hand
  it over.
params:
  objects: {type: list, doc: the objects on the table (the building's names)}
  request: {type: str, doc: "what to bring, in words"}
  person: {type: person, doc: whom to bring it to}
  place: {type: location, doc: where they are}
root:
  sequence:
    children:
      - retry:  # a grasp that slipped: try once more
          times: 2
          child:
            fetch_object: {objects: "${objects}", request: "${request}", object: "{object}"}
      - execute_plan: {goal: "loc(${place})", max_failures: 3}
      - hand_over: {person: "${person}", item: "{object}"}
      - release: {}
      - stop: {}
