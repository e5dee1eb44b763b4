tree: collect_mail
doc: >
  The seed's task: collect everyone's mail. Whoever passed their mail to someone else (the
  knowledge base's passto) has it collected with theirs, so the plan never visits them.
params:
  max_failures: {type: int, default: 4, doc: failures in a row before giving up}
  time_allowed: {type: float, default: 3600.0, doc: seconds of mission time}
root:
  timeout:
    seconds: "${time_allowed}"
    child:
      sequence:
        children:
          - for_everyone: {fluent: "mailcollected(P)", goal: "{goal}"}
          - say: {text: "I am collecting the mail."}
          - execute_plan: {goal: "{goal}", max_failures: "${max_failures}"}
          - say: {text: "I have everyone's mail."}
          - stop: {}
