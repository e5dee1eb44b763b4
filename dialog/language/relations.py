"""The relations people describe places by, over the facts places.py derives from the building's
geometry (dialog/language/layout.py says how each fact is measured). Coordinates are decimetres
in the building's own frame: east(X,E), north(X,N) (the building says where north is).

Facts: wall(A,B) two rooms share a wall; joined(A,B) a door or an open connection between two
rooms; across_from(A,B) they face each other across a corridor (across_near: not quite, a few
metres apart along it); end_of(R,C) room R is at an end
of corridor C; corner(R) R is in a corner of its floor; near(A,B) centres within 6 m;
beside(R,T) thing T is by room R. ref(Y): what a nested description ("the kitchen" of "next to
the kitchen") may mean, written by the grounding for each query: the rules that compute a
relation from positions only consider those.
"""

RULES = r"""
office(L) :- owns(P,L), person(P), room(L), not kind_given(L).
of(X,F) :- on(X,F), floor(F).
of(L,P) :- owns(P,L), person(P).
on(P,F) :- owns(P,L), on(L,F), person(P).

% next to, beside, by, adjacent to: a shared wall or a door between
next_to(A,B) :- wall(A,B).
next_to(A,B) :- joined(A,B).
beside(R,T) :- in(T,S), next_to(R,S), thing(T).
beside(A,B) :- next_to(A,B).

% behind, backs up to: a shared wall without a door
behind(A,B) :- wall(A,B), not joined(A,B).

% at the end of a corridor (any corridor, when none is named)
at_end(R) :- end_of(R,C).

% near: within 6 m, or next to or across from each other
near(A,B) :- next_to(A,B).
near(A,B) :- across_from(A,B).

% someone, in a relation: their office ("the pod beside Dr. Nagel")
next_to(X,P) :- person(P), owns(P,L), next_to(X,L).
beside(X,P) :- person(P), owns(P,L), beside(X,L).
across_from(X,P) :- person(P), owns(P,L), across_from(X,L).
behind(X,P) :- person(P), owns(P,L), behind(X,L).
near(X,P) :- person(P), owns(P,L), near(X,L).
east(P,E) :- person(P), owns(P,L), east(L,E).
north(P,N) :- person(P), owns(P,L), north(L,N).

% between A and B: beside both (next to a room, by a thing)
between(X,A,B) :- ref(A), ref(B), A != B, beside(X,A), beside(X,B), X != A, X != B, place(X).

% The loose readings, used only when nothing fits the strict one (the grounding's second tier):
% next to = also across the corridor or near; across from = also a few metres askew; near = anywhere on
% the floor (the closest is chosen); between = on the way from A to B, at most a quarter of the way
% from the line between them.
next_to_loose(A,B) :- next_to(A,B).
next_to_loose(A,B) :- across_from(A,B).
next_to_loose(A,B) :- near(A,B).
beside_loose(A,B) :- beside(A,B).
beside_loose(A,B) :- next_to_loose(A,B).
across_from_loose(A,B) :- across_from(A,B).
across_from_loose(A,B) :- across_near(A,B).
across_from_loose(X,P) :- person(P), owns(P,L), across_near(X,L).
near_loose(A,B) :- near(A,B).
near_loose(X,Y) :- ref(Y), place(X), X != Y, on(X,F), on(Y,F), floor(F).  % then the closest (floorplan.NEAREST_OF)
between_loose(X,A,B) :- between(X,A,B).
between_loose(X,A,B) :- ref(A), ref(B), A != B, room(X), X != A, X != B, on(X,F), on(A,F), on(B,F), floor(F),
    east(X,XE), north(X,XN), east(A,AE), north(A,AN), east(B,BE), north(B,BN),
    D = (XE-AE)*(BE-AE) + (XN-AN)*(BN-AN), L = (BE-AE)*(BE-AE) + (BN-AN)*(BN-AN), D > 0, D < L,
    C = (XE-AE)*(BN-AN) - (XN-AN)*(BE-AE), 4*|C| <= L.

% north of Y (south, east, west of): on Y's floor, at least a metre that way, within 45 degrees of it
north_of(X,Y) :- ref(Y), place(X), X != Y, on(X,F), on(Y,F), floor(F), north(X,XN), north(Y,YN),
    east(X,XE), east(Y,YE), XN - YN >= 10, |XE-YE| <= XN - YN.
south_of(X,Y) :- ref(Y), place(X), X != Y, on(X,F), on(Y,F), floor(F), north(X,XN), north(Y,YN),
    east(X,XE), east(Y,YE), YN - XN >= 10, |XE-YE| <= YN - XN.
east_of(X,Y) :- ref(Y), place(X), X != Y, on(X,F), on(Y,F), floor(F), north(X,XN), north(Y,YN),
    east(X,XE), east(Y,YE), XE - YE >= 10, |XN-YN| <= XE - YE.
west_of(X,Y) :- ref(Y), place(X), X != Y, on(X,F), on(Y,F), floor(F), north(X,XN), north(Y,YN),
    east(X,XE), east(Y,YE), YE - XE >= 10, |XN-YN| <= YE - XE.
"""
