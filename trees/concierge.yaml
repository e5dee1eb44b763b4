tree: concierge
doc: >
  Take requests in people's own words: ask how to help and hold the dialog until the person
  confirms what they want (go somewhere, or bring an item to someone), plan for it and carry it
  out, come back, then ask whether that was right and learn from the conversation if it was.
params:
  channel: {type: str, default: screen, doc: voice or screen}
  lexicon: {type: str, default: "", doc: "learned lexicon folder ('': the data folder's learned/, 'none': this run only)"}
  max_failures: {type: int, default: 4, doc: failures in a row before giving up}
  requests: {type: int, default: 1, doc: requests to take one after another (each learns from the last)}
root:
  sequence:
    children:
      - repeat:
          name: requests
          times: "${requests}"
          child:
            sequence:
              name: request
              children:
                - understand_command:
                    channel: "${channel}"
                    lexicon: "${lexicon}"
                    goal: "{goal}"
                    request: "{request}"
                    conversation: "{conversation}"
                    back: "{back}"
                - execute_plan: {goal: "{goal}", max_failures: "${max_failures}"}
                - execute_plan: {name: come_back, goal: "{back}", max_failures: "${max_failures}"}
                - learn_from_conversation:
                    request: "{request}"
                    conversation: "{conversation}"
                    channel: "${channel}"
                    lexicon: "${lexicon}"
      - stop: {}
