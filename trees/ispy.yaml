tree: ispy
doc: >
  Play I Spy at a table (Thomason et al. 2016): explore each object with every behaviour, then take
  turns with the person there describing and guessing objects; every answer teaches the words,
  and what they mean is kept (the data folder's learned/ispy.json) for later games and fetches.
params:
  objects: {type: list, doc: the objects on the table (the building's names)}
  rounds: {type: int, default: 4, doc: rounds (the person's turn and the robot's)}
  trials: {type: int, default: 2, doc: explorations of each object (kept ones count)}
  channel: {type: str, default: screen, doc: voice or screen}
root:
  sequence:
    children:
      - say: {text: "Let's play I Spy. First I will feel each of these objects."}
      - play_ispy: {objects: "${objects}", rounds: "${rounds}", trials: "${trials}", channel: "${channel}",
                    guesses: "{guesses}"}
      - say: {text: "Thanks for playing!"}
      - stop: {}
