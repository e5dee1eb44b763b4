"""The words people describe places by on a floor plan, as lexicon entries made from a few templates:
relations ("the pod next to the lounge", "that backs up to the kitchen", "go across the hall from
..."), "between A and B", directions ("the upper left office", "the lab on the right", "furthest to
the east"), the corner / middle / largest one. Upper is north and left is west, as a plan is drawn,
whichever way the building's map is turned (its `north`).

What each relation means on the floor plan is in dialog.language.relations; how the corner, middle
and farthest one are chosen, in dialog.language.grounding. Multi-word phrases are one token, joined
by `_` (words.tokens joins up to four words, longest first).
"""

from __future__ import annotations

from dialog.language.words import Entry

# relation (the ASP predicate, x related to y) -> the words for it
RELATIONS = {
    "next_to": ("next_to", "adjacent_to", "right_next_to", "next_door_to", "alongside", "neighboring",
                "neighbouring"),
    "beside": ("beside", "by", "right_by", "right_beside"),
    "across_from": ("across_from", "across", "directly_across", "right_across", "across_the_hall_from",
                    "across_the_hallway_from", "opposite", "opposite_to", "opposite_from", "directly_across_from",
                    "right_across_from", "in_front_of", "facing"),
    "behind": ("behind", "right_behind", "directly_behind", "backs_up_to", "backs_onto", "backing_onto",
               "backing_up_to", "shares_a_wall_with", "sharing_a_wall_with", "back_to_back_with"),
    "end_of": ("at_the_end_of", "at_the_far_end_of"),
    "near": ("near", "near_to", "close_to", "nearby"),
    "north_of": ("north_of", "to_the_north_of", "above", "just_above", "right_above"),  # a plan's up is north
    "south_of": ("south_of", "to_the_south_of", "below", "just_below", "right_below", "beneath", "under"),
    "east_of": ("east_of", "to_the_east_of", "right_of", "to_the_right_of", "on_the_right_of"),
    "west_of": ("west_of", "to_the_west_of", "left_of", "to_the_left_of", "on_the_left_of"),
}
# a relation's word: after a noun, with or without a determiner; after "is"; after "go"
RELATION_FRAMES = (
    (r"(N\N)/NP", r"\y P x.(P(x) & {r}(x,y))"),
    (r"(N\N)/N", r"\Q P x.(P(x) & {r}(x,the(Q)))"),
    ("PRED/NP", r"\y x.{r}(x,y)"),
    ("PRED/N", r"\Q x.{r}(x,the(Q))"),
    ("PP/NP", r"\y.the(\x.(room(x) & {r}(x,y)))"),
)
BETWEEN = ("between", "in_between", "inbetween", "in_the_middle_of", "midway_between", "right_between")
CLOSEST = ("closest_to", "nearest_to")

# chooser (grounding's CHOOSERS) -> words before a noun ("the upper left office"), words after it or
# after "is" ("the lab on the right", "that is in the middle")
_SIDES = {"most_east": ("east", "right"), "most_west": ("west", "left")}
_ENDS = {"most_north": ("north", "top"), "most_south": ("south", "bottom")}
BEFORE = {
    "most_north": ("north", "northern", "northernmost", "northmost", "upper", "top", "uppermost", "topmost",
                   "furthest_north", "farthest_north", "most_northern"),
    "most_south": ("south", "southern", "southernmost", "southmost", "lower", "bottom", "lowest", "bottommost",
                   "furthest_south", "farthest_south", "most_southern"),
    "most_east": ("east", "eastern", "easternmost", "eastmost", "right", "rightmost", "far_right", "right_hand",
                  "right_side", "furthest_east", "farthest_east", "most_eastern"),
    "most_west": ("west", "western", "westernmost", "westmost", "left", "leftmost", "far_left", "left_hand",
                  "left_side", "furthest_west", "farthest_west", "most_western"),
    "middle": ("middle", "center", "centre", "central", "centermost", "centremost", "innermost"),
    "corner": ("corner",),
    "smallest": ("smallest", "tiniest", "littlest"),  # of places: "small", "big" are for objects' looks
    "largest": ("largest", "biggest"),
}
AFTER = {
    **{c: (f"furthest_to_the_{d}", f"farthest_to_the_{d}", f"closest_to_the_{d}", f"furthest_{d}", f"farthest_{d}",
           f"on_the_{d}_side") for c, d in (("most_north", "north"), ("most_south", "south"),
                                              ("most_east", "east"), ("most_west", "west"))},
    "middle": ("in_the_middle", "in_the_center", "in_the_centre"),
    "corner": ("in_the_corner",),
}
for _chooser, (_, _side) in _SIDES.items():
    AFTER[_chooser] += (f"on_the_{_side}", f"on_the_far_{_side}", f"on_the_{_side}_side", f"to_the_far_{_side}",
                        f"at_the_far_{_side}")
for _chooser, (_way, _end) in _ENDS.items():
    AFTER[_chooser] += (f"at_the_{_end}", f"on_the_{_end}", f"on_the_{_way}_end", f"at_the_{_way}_end")
COMPASS = {"northeast": ("most_north", "most_east"), "northwest": ("most_north", "most_west"),
           "southeast": ("most_south", "most_east"), "southwest": ("most_south", "most_west")}

OTHERS = [
    ("to", "PP/N", r"\P.the(P)"),  # a place without a determiner: "go to east lab"
    ("room", r"N\N", r"\P.P"),  # "the pod room"
    ("hall", "N", r"\x.corridor(x)"),
    ("hallway", "N", r"\x.corridor(x)"),
    ("corner", "N", r"\x.corner(x)"),  # "in the bottom right corner"
    ("in", r"((N\N)/N)/(NP/N)", r"\D Q P x.(Q(x) & P(x))"),  # "the pod in the bottom right corner": the pod's own words
    ("of_the_building", r"N\N", r"\P.P"),  # "the pod in the center of the building"
    *((w, r"N\N", r"\P.P") for w in ("of_the_map", "on_the_map", "of_the_floor", "of_the_plan", "on_the_plan",
                                      "of_the_floor_plan", "on_the_floor_plan")),  # "the lab on the right of the map"
    ("at_the_end", r"N\N", r"\P x.(P(x) & at_end(x))"),
    ("at_the_far_end", r"N\N", r"\P x.(P(x) & at_end(x))"),
    ("and", r"(PRED\PRED)/PRED", r"\R Q x.(Q(x) & R(x))"),  # "that is between a pod and a lounge and across from a lab"
    ("and", r"((N\N)\(N\N))/(N\N)", r"\R Q P.R(Q(P))"),  # "the pod next to the conference room and across from the lab"
]


# relations people use to single one place out, read as the closest of those it fits: "the room to
# the west of Dave's office" is the next one west, not every room that way; "the lab near Dr. Smalt's
# office" is the lab nearest it (and, when none is within NEAR, still the nearest: the loose reading)
NEAREST_OF = ("near", "north_of", "south_of", "east_of", "west_of")


def _relation(relation: str, meaning: str) -> str:
    """A relation frame's meaning, with "the closest of them" for the relations of NEAREST_OF."""
    if relation not in NEAREST_OF:
        return meaning.format(r=relation)
    pair = "{r}(x,y)" if "{r}(x,y)" in meaning else "{r}(x,the(Q))"
    return meaning.replace(pair, f"({pair} & closest{pair[3:]})").format(r=relation)


def floorplan_entries() -> list[Entry]:
    """Every entry of the floor plan's words."""
    entries = [Entry(w, c, _relation(r, m)) for r, words in RELATIONS.items() for w in words
               for c, m in RELATION_FRAMES]
    for word in BETWEEN:
        for first in ("NP", "N"):
            for second in ("NP", "N"):
                a = ("a", "a") if first == "NP" else ("A", "the(A)")
                b = ("b", "b") if second == "NP" else ("B", "the(B)")
                entries.append(Entry(word, rf"(((N\N)/{second})/CONJ)/{first}",
                                     rf"\{a[0]} c {b[0]} P x.(P(x) & between(x,{a[1]},{b[1]}))"))
        entries += [Entry(word, "((PRED/NP)/CONJ)/NP", r"\a c b x.between(x,a,b)"),
                    Entry(word, "((PP/NP)/CONJ)/NP", r"\a c b.the(\x.(room(x) & between(x,a,b)))")]
    entries += [Entry(w, r"(N\N)/NP", r"\y P x.(P(x) & closest(x,y))") for w in CLOSEST]
    for chooser, words in BEFORE.items():
        entries += [Entry(w, "N/N", rf"\P x.(P(x) & {chooser}(x))") for w in words]
    for chooser, words in AFTER.items():
        for w in words:
            entries += [Entry(w, r"N\N", rf"\P x.(P(x) & {chooser}(x))"), Entry(w, "PRED", rf"\x.{chooser}(x)"),
                        Entry(w, "PRED/PRED", rf"\Q x.({chooser}(x) & Q(x))")]
    for word, (one, other) in COMPASS.items():
        entries += [Entry(w, "N/N", rf"\P x.(P(x) & {one}(x) & {other}(x))") for w in (word, word + "ern")]
    entries += [Entry(w, c, m) for w, c, m in OTHERS]
    return entries
