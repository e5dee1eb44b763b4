"""Commands in people's own words, understood and learned from conversations (Section 7 of the paper).

    words.py     the building's words (names, kinds, items, things) as lexicon entries
    names.py     a person's name as people write it: its parts, every order, titles before and after
    spelling.py  mistyped words mended into the building's words (edit distance, run together)
    lexicon.py   grammar.ccg + floorplan.py + the building's words + learned entries, as one nltk.ccg lexicon
    floorplan.py the words for where places are (next to, behind, between, the upper left one ...)
    parser.py    CCG chart parsing into typed lambda meanings, ranked by learned weights
    places.py    the building as ASP facts: kinds, owners, floors, and relations from its geometry
    layout.py    that geometry: shared walls, facing doors, corridor ends, floor corners, north
    relations.py the ASP rules of the relations (what next to, behind, between ... mean)
    grounding.py descriptions -> clingo queries -> the building's names; actions -> goals
    agent.py     the dialog: a belief over the goal, questions, confirmation
    understanding.py  one command understood: the goal or the question, and the belief over its slots
    learning.py  confirmed conversations -> new entries and weights, kept in learned/lexicon.json
    users.py     simulated users for bench/language.py (Table 2)
"""
