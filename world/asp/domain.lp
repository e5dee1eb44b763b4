% The BWIBots' domain in the style of action language BC, compiled by hand to incremental ASP.
%
%   holds(F, T)     fluent F is true in state T          nholds(F, T)  F is false in state T
%   occurs(A, T)    action A takes the robot from state T-1 to state T (exactly one per step;
%                   noop only at the end of a plan)
%
% Programs: base (static laws, the initial state), state(t) (static laws in every state),
% step(t) (dynamic laws, inertia, nonexecutable laws, costs) and check(t) (the goal at t).
% Facts (rooms, doors, people, costs, the initial state, the goal) come from world/facts.py,
% written from the Building and the knowledge base.

#program base.

#defined connected/2. #defined elevator_stop/4. #defined floor_rank/2. #defined object/1.
#defined object_in/2. #defined person/1. #defined passto/2. #defined notinside/2. #defined item/1.
#defined item_at/2. #defined locked/1. #defined battery_max/1. #defined level/1. #defined init/1.
#defined goal/1. #defined goal_not/1. #defined planned/2. #defined move_cost/4. #defined fixed/2.
#defined learned_fixed/2. #defined obs/2. #defined obs_not/2. #defined read_battery/1. #defined approach_side/3. #defined person_place/1.
#defined out_of_reach/2. #defined out_of_reach/1. #defined resource/1. #defined reserved/3. #defined on_route/2.

location(R) :- room(R).
dooracc(R1, D, R2) :- hasdoor(R1, D), hasdoor(R2, D), R1 != R2.
% acc: reachable without a door (open connectivity), symmetric and recursive.
acc(R1, R2) :- connected(R1, R2).
acc(R2, R1) :- acc(R1, R2).
acc(R1, R3) :- acc(R1, R2), acc(R2, R3), R1 != R3.

elevator_door(D) :- elevator_stop(_, _, _, D).
same_shaft(R1, R2, E) :- elevator_stop(E, F1, R1, _), elevator_stop(E, F2, R2, _), F1 != F2.
above(F2, F1) :- floor_rank(F1, N1), floor_rank(F2, N2), N2 > N1.
goes(E, F, up) :- elevator_stop(E, F, _, _), elevator_stop(E, F2, _, _), above(F2, F).
goes(E, F, down) :- elevator_stop(E, F, _, _), elevator_stop(E, F2, _, _), above(F, F2).
% an elevator that stops at one floor of this building (a map of one floor): its other floors are not
% in it, so it goes nowhere the plan knows of; called, it comes all the same and opens its door there
goes(E, F, up) :- elevator_stop(E, F, _, _), not 2 { elevator_stop(E, F2, _, _) : floor_rank(F2, _) }.

action(approach(D)) :- door(D).
action(gothrough(D)) :- door(D).
action(opendoor(D)) :- door(D), not elevator_door(D).
action(callelevator(E, Dir)) :- goes(E, _, Dir).
action(changefloor(R)) :- elevator_stop(_, _, R, _).
action(goto(O)) :- object(O).
% enter(R): into a location joined to another without a door (acc), never an elevator's cab, nor a
% location no cell of which the robot's navigation can drive to (out_of_reach(R)); and only into one
% the robot may have a reason to be in (destination(R), below): else every location of every open
% group would be a place it might be at every step, and the search for the cheapest plan twice as long
action(enter(R)) :- acc(_, R), destination(R), not elevator_stop(_, _, R, _), not out_of_reach(R).
action(askploc(P, O)) :- person(P), person(O), P != O.
action(searchroom(P, R)) :- person(P), person_place(R).
action(collectmail(P)) :- person(P).
action(pickup(I)) :- item(I).
action(deliver(P, I)) :- person(P), item(I).
action(putdown(I)) :- item(I).
action(recharge) :- battery_max(_).
action(noop).

% actions that move the robot: they leave doors and objects behind, and drain the battery
moves(approach(D)) :- action(approach(D)).
moves(gothrough(D)) :- action(gothrough(D)).
moves(changefloor(R)) :- action(changefloor(R)).
moves(goto(O)) :- action(goto(O)).
moves(enter(R)) :- action(enter(R)).
moves(searchroom(P, R)) :- action(searchroom(P, R)).

holds(F, 0) :- init(F).

% Where the robot may have a reason to be, by what the goal is about. A location in the goal; for a goal
% about people, where each is known to be, and where anyone whose place is not known may be; where items
% are to be had; the charger's; an object's the goal is about. A goal about anything else (that something
% not hold, a battery level, holding an item ...) may need the robot anywhere. Reaching a door or a
% location never needs the robot to stop in a third location of an open group on the way: acc is
% transitive and approach(D) reaches a door of the group from anywhere in it.
about_doors(loc(R)) :- goal(loc(R)).
about_doors(visited(D)) :- goal(visited(D)).
about_doors(facing(D)) :- goal(facing(D)).
about_doors(beside(D)) :- goal(beside(D)).
about_doors(open(D)) :- goal(open(D)).
about_doors(near(O)) :- goal(near(O)).
about_doors(carried_to(I, S, R)) :- goal(carried_to(I, S, R)).  % its rooms: where the item is had (item_at), and R
about_people(served(P, I)) :- goal(served(P, I)).
about_people(mailcollected(P)) :- goal(mailcollected(P)).
about_people(inside(P, R)) :- goal(inside(P, R)).
people_errand :- about_people(_).
anywhere :- goal(F), not about_doors(F), not about_people(F).
anywhere :- goal_not(_).
placed_at_start(P) :- init(inside(P, _)).
% where P may be: not where P was found not to be, and for someone who walks a route, on it while any
% place of it may still be (their "not there" on it fades: world/knowledge.py); off it only once it is
% all ruled out
ruled_out(P, R) :- notinside(P, R).
route_open(P) :- on_route(P, R), person_place(R), not notinside(P, R).
ruled_out(P, R) :- route_open(P), person_place(R), not on_route(P, R).
destination(R) :- planned(enter(R), _).  % a plan being carried out or checked
destination(R) :- goal(loc(R)).
destination(R) :- goal(inside(_, R)).
destination(R) :- goal(carried_to(_, _, R)).
destination(R) :- people_errand, init(inside(_, R)).
destination(R) :- people_errand, person(P), not placed_at_start(P), person_place(R), not ruled_out(P, R).
destination(R) :- item_at(_, R).
destination(R) :- object_in(charger, R).
destination(R) :- object_in(O, R), goal(near(O)).
destination(R) :- anywhere, location(R).

% actions done where the robot stands, without moving
here(collectmail(P)) :- action(collectmail(P)).
here(pickup(I)) :- action(pickup(I)).
here(deliver(P, I)) :- action(deliver(P, I)).
here(putdown(I)) :- action(putdown(I)).
here(askploc(P, O)) :- action(askploc(P, O)).

% fixed costs by kind of action, unless one action's own duration has been learned
kind(gothrough(D), gothrough) :- action(gothrough(D)).
kind(opendoor(D), opendoor) :- action(opendoor(D)).
kind(callelevator(E, Dir), callelevator) :- action(callelevator(E, Dir)).
kind(changefloor(R), changefloor) :- action(changefloor(R)).
kind(askploc(P, O), askploc) :- action(askploc(P, O)).
kind(searchroom(P, R), searchroom) :- action(searchroom(P, R)).
kind(collectmail(P), collectmail) :- action(collectmail(P)).
kind(pickup(I), pickup) :- action(pickup(I)).
kind(deliver(P, I), deliver) :- action(deliver(P, I)).
kind(putdown(I), putdown) :- action(putdown(I)).
kind(recharge, recharge) :- action(recharge).
kind(noop, noop).
learned(A) :- learned_fixed(A, _).
fixed_cost(A, C) :- learned_fixed(A, C), action(A).
fixed_cost(A, C) :- kind(A, K), fixed(K, C), not learned(A).

% Other robots' reservations of shared resources (world/resources.py, app/fleet/reservations.py):
% reserved(R, Start, End), deciseconds from now. A step that comes into R (uses, below) at time T
% (the costs of the steps before it summed) while one of R's windows is open, or one opens before
% the step is done (T < End, T + its cost > Start), waits there for it to end: End - T, paid in the
% plan's cost (waits_for), so the cheapest plan waits its turn, or goes another way when that costs
% less than the wait. Linear conditions on the plan's sums, never a clock of every value it may
% take (grounding stays the size of the plan's steps); the waits before a step are not in its T.
reservations :- reserved(_, _, _).

#show occurs/2. #show holds/2. #show step_cost/2. #show waits_for/3.

#program state(t).

% one place at a time, for the robot and for each person; one battery level
nholds(loc(R2), t) :- holds(loc(R1), t), location(R2), R1 != R2.
nholds(inside(P, R2), t) :- holds(inside(P, R1), t), person_place(R2), R1 != R2.
nholds(battery(L2), t) :- holds(battery(L1), t), level(L2), L1 != L2.
:- holds(F, t), nholds(F, t).
:- not 1 { holds(loc(R), t) : location(R) } 1.
% mail passed on: whoever passed their mail to P has it collected when P's is (recursive)
holds(mailcollected(P1), t) :- holds(mailcollected(P2), t), passto(P1, P2).
% facing a door means being beside it
holds(beside(D), t) :- holds(facing(D), t).

known_place(P, t) :- holds(inside(P, _), t).
calling(E, F1, F2, t) :- holds(called(E, up), t), elevator_stop(E, F1, _, _), elevator_stop(E, F2, _, _), above(F2, F1).
calling(E, F1, F2, t) :- holds(called(E, down), t), elevator_stop(E, F1, _, _), elevator_stop(E, F2, _, _), above(F1, F2).

% where the robot stands, for the cost of its next move
point(door(D), t) :- holds(beside(D), t).
point(obj(O), t) :- holds(near(O), t).
placed(t) :- point(door(_), t).
placed(t) :- point(obj(_), t).
point(centre(R), t) :- holds(loc(R), t), not placed(t).

#program step(t).

{ occurs(A, t) : action(A) } = 1.
:- occurs(noop, t - 1), not occurs(noop, t).
:- planned(A, t), not occurs(A, t).  % monitoring: the rest of a plan, fixed

% Symmetry breaking (the order of actions that commute does not matter): what the robot does
% where it stands comes before it approaches a door of the same room, and collecting mail,
% picking up and delivering to several people at one place go in a fixed order. Entering one
% location and then another of the same open group is the second alone (acc is transitive, and the
% straight way is never the longer).
:- occurs(approach(D), t - 1), occurs(A, t), here(A).
:- occurs(enter(R1), t - 1), occurs(enter(R2), t).
:- occurs(collectmail(P1), t - 1), occurs(collectmail(P2), t), P1 > P2.
:- occurs(pickup(I1), t - 1), occurs(pickup(I2), t), I1 > I2.
:- occurs(deliver(P1, I1), t - 1), occurs(deliver(P2, I2), t), (P1, I1) > (P2, I2).
:- occurs(putdown(I1), t - 1), occurs(putdown(I2), t), I1 > I2.

% inertia
holds(F, t) :- holds(F, t - 1), not nholds(F, t).

moved(t) :- occurs(A, t), moves(A).
nholds(beside(D), t) :- moved(t), holds(beside(D), t - 1), not occurs(approach(D), t), not occurs(gothrough(D), t).
nholds(facing(D), t) :- moved(t), holds(facing(D), t - 1), not occurs(approach(D), t).
nholds(near(O), t) :- moved(t), holds(near(O), t - 1), not occurs(goto(O), t).
% facing or beside a door holds only in one of its rooms: a location observed elsewhere (the robot
% backed out of a doorway it could not pass, or was carried off) ends both
nholds(facing(D), t) :- holds(facing(D), t - 1), holds(loc(R), t), not hasdoor(R, D).
nholds(beside(D), t) :- holds(beside(D), t - 1), holds(loc(R), t), not hasdoor(R, D).

% the battery drains by default with every move (unless the robot read its level); never run flat
holds(battery(L - 1), t) :- moved(t), holds(battery(L), t - 1), L > 0, not read_battery(t).
:- moved(t), holds(battery(0), t - 1).

% approach(D): to D's approach point on this side, facing it; or, for a door of a location joined
% to this one without a door (acc), on the side approach_side says, which the robot then is in
holds(facing(D), t) :- occurs(approach(D), t).
holds(visited(D), t) :- occurs(approach(D), t).
holds(loc(R2), t) :- occurs(approach(D), t), holds(loc(R1), t - 1), approach_side(D, R1, R2).
:- occurs(approach(D), t), holds(loc(R), t - 1), not hasdoor(R, D), not approach_side(D, R, _).
:- occurs(approach(D), t), holds(facing(D), t - 1).
% nor to a side whose approach point the robot's navigation cannot drive to (out_of_reach(D, Side):
% its map leaves the way there narrower than the robot)
:- occurs(approach(D), t), holds(loc(R), t - 1), hasdoor(R, D), out_of_reach(D, R).
:- occurs(approach(D), t), holds(loc(R), t - 1), approach_side(D, R, S), out_of_reach(D, S).

% gothrough(D): to the other side, beside D (elevator doors close behind the robot)
holds(loc(R2), t) :- occurs(gothrough(D), t), holds(loc(R1), t - 1), dooracc(R1, D, R2).
nholds(open(D), t) :- occurs(gothrough(D), t), elevator_door(D).
:- occurs(gothrough(D), t), not holds(facing(D), t - 1).
:- occurs(gothrough(D), t), holds(loc(R), t - 1), not hasdoor(R, D).
:- occurs(gothrough(D), t), holds(impassable(D), t - 1).  % it drove at the doorway and got no closer (this errand)
:- occurs(gothrough(D), t), not holds(open(D), t - 1).
:- occurs(gothrough(D), t), holds(loc(R1), t - 1), dooracc(R1, D, R2), out_of_reach(D, R2).

% opendoor(D): ask someone nearby to open it
holds(open(D), t) :- occurs(opendoor(D), t).
:- occurs(opendoor(D), t), not holds(facing(D), t - 1).
:- occurs(opendoor(D), t), holds(open(D), t - 1).
:- occurs(opendoor(D), t), locked(D).
:- occurs(opendoor(D), t), holds(jammed(D), t - 1).  % someone tried it and it would not give
:- occurs(opendoor(D), t), holds(unattended(D), t - 1).  % asked, and nobody near answered (this errand)

% callelevator(E, Dir): from the landing, facing the elevator's door; the door opens. A door
% already open (held for a robot that just left the cab) may be called too: the call says which
% way to go, and without it an open elevator door would be a dead end.
holds(open(D), t) :- occurs(callelevator(E, Dir), t), holds(facing(D), t - 1), elevator_stop(E, _, _, D).
holds(called(E, Dir), t) :- occurs(callelevator(E, Dir), t).
:- occurs(callelevator(E, Dir), t), not 1 { holds(facing(D), t - 1) : elevator_stop(E, _, _, D) }.
:- occurs(callelevator(E, Dir), t), holds(loc(R), t - 1), elevator_stop(E, _, R, _).
:- occurs(callelevator(E, Dir), t), holds(facing(D), t - 1), elevator_stop(E, F, _, D), not goes(E, F, Dir).
:- occurs(callelevator(E, Dir), t), holds(out_of_service(E), t - 1).  % a call failed: it will not come

% changefloor(R2): ride in the cab to its stop R2 on another floor, which opens there; or, in R2 with
% its door closed (it closed while the robot waited inside for its way out to clear), press this
% floor's button: the door opens again (without it a robot shut in a cab had no plan)
holds(loc(R2), t) :- occurs(changefloor(R2), t).
holds(open(D2), t) :- occurs(changefloor(R2), t), elevator_stop(_, _, R2, D2).
nholds(called(E, Dir), t) :- occurs(changefloor(R2), t), holds(called(E, Dir), t - 1).
:- occurs(changefloor(R2), t), holds(loc(R1), t - 1), not same_shaft(R1, R2, _), R1 != R2.
:- occurs(changefloor(R), t), holds(loc(R), t - 1), elevator_stop(_, _, R, D), holds(open(D), t - 1).
:- occurs(changefloor(R2), t), holds(loc(R1), t - 1), same_shaft(R1, R2, E),
   elevator_stop(E, F1, R1, _), elevator_stop(E, F2, R2, _), not calling(E, F1, F2, t - 1).

% goto(O): to an object in this location
holds(near(O), t) :- occurs(goto(O), t).
:- occurs(goto(O), t), holds(loc(R), t - 1), not object_in(O, R).
:- occurs(goto(O), t), holds(near(O), t - 1).

% enter(R2): to where the robot arrives in R2 (its most central cell navigation can reach), from a
% location joined to it without a door
holds(loc(R2), t) :- occurs(enter(R2), t).
enterable(R2, t) :- holds(loc(R1), t - 1), acc(R1, R2), action(enter(R2)).
:- occurs(enter(R2), t), not enterable(R2, t).

% recharge: at the charger
holds(battery(M), t) :- occurs(recharge, t), battery_max(M), not read_battery(t).
:- occurs(recharge, t), not holds(near(charger), t - 1).
:- occurs(recharge, t), holds(battery(M), t - 1), battery_max(M).

% askploc(P, O): ask P, here, where O is. A sensing action: the plan assumes an answer,
% execution learns the real one.
1 { holds(inside(O, R), t) : person_place(R), not ruled_out(O, R) } 1 :- occurs(askploc(P, O), t).
:- occurs(askploc(P, O), t), holds(loc(R), t - 1), not holds(inside(P, R), t - 1).
:- occurs(askploc(P, O), t), not holds(knows(P, ploc(O)), t - 1).
:- occurs(askploc(P, O), t), known_place(O, t - 1).

% searchroom(P, R): look for P in the room the robot is in; the plan assumes P is found
holds(inside(P, R), t) :- occurs(searchroom(P, R), t).
:- occurs(searchroom(P, R), t), not holds(loc(R), t - 1).
:- occurs(searchroom(P, R), t), known_place(P, t - 1).
:- occurs(searchroom(P, R), t), ruled_out(P, R).

% collectmail(P): from P, in the same place
holds(mailcollected(P), t) :- occurs(collectmail(P), t).
:- occurs(collectmail(P), t), holds(loc(R), t - 1), not holds(inside(P, R), t - 1).
:- occurs(collectmail(P), t), holds(mailcollected(P), t - 1).

% pickup(I): where I is to be had; carried from there (what moving it is about)
holds(holding(I), t) :- occurs(pickup(I), t).
holds(carried_from(I, S), t) :- occurs(pickup(I), t), holds(loc(S), t - 1).
:- occurs(pickup(I), t), holds(loc(R), t - 1), not item_at(I, R).
:- occurs(pickup(I), t), holds(holding(I), t - 1).

% deliver(P, I): hand I to P, in the same place
holds(served(P, I), t) :- occurs(deliver(P, I), t).
nholds(holding(I), t) :- occurs(deliver(P, I), t).
nholds(carried_from(I, S), t) :- occurs(deliver(P, I), t), holds(carried_from(I, S), t - 1).
:- occurs(deliver(P, I), t), not holds(holding(I), t - 1).
:- occurs(deliver(P, I), t), holds(loc(R), t - 1), not holds(inside(P, R), t - 1).

% putdown(I): leave I where the robot is; carried from S, it has been carried from S to here (R)
holds(carried_to(I, S, R), t) :- occurs(putdown(I), t), holds(carried_from(I, S), t - 1), holds(loc(R), t - 1).
nholds(holding(I), t) :- occurs(putdown(I), t).
nholds(carried_from(I, S), t) :- occurs(putdown(I), t), holds(carried_from(I, S), t - 1).
:- occurs(putdown(I), t), not holds(holding(I), t - 1).

% costs (deciseconds): moves from where the robot stands, the rest fixed
step_cost(C, t) :- occurs(A, t), holds(loc(R), t - 1), point(X, t - 1), move_cost(A, R, X, C).
step_cost(C, t) :- occurs(A, t), fixed_cost(A, C).
#minimize { C, t : step_cost(C, t) }.

% the shared resources a step uses: the door it goes through or asks to be opened, the elevator it
% rides, the narrow corridor it comes into; waiting for another robot's reservation of one
uses(D, t) :- occurs(gothrough(D), t), not in_cab_of(D, t - 1), resource(D).
uses(D, t) :- occurs(opendoor(D), t), resource(D).
% an elevator's landing (named by the car's door there): coming up to it, calling from it, going into
% the cab from it; the call is not the car's (the car comes for the caller once the one before is out)
in_cab_of(D, t) :- holds(loc(R), t), elevator_stop(_, _, R, D).
uses(D, t) :- occurs(approach(D), t), elevator_door(D), not in_cab_of(D, t - 1), resource(D).
uses(D, t) :- occurs(callelevator(E, Dir), t), holds(facing(D), t - 1), elevator_stop(E, _, _, D), resource(D).
uses(E, t) :- occurs(changefloor(R), t), elevator_stop(E, _, R, _), resource(E).
uses(E, t) :- occurs(gothrough(D), t), elevator_stop(E, _, _, D), resource(E).  % its door: one use, in to out
uses(E, t) :- holds(loc(R), t - 1), elevator_stop(E, _, R, _), resource(E).
uses(R, t) :- holds(loc(R), t), not holds(loc(R), t - 1), resource(R).
% only its first use of R waits: coming back to R later (after killing time elsewhere) must not
% dodge the windows its first use runs into
used_before(R, t) :- uses(R, T2), T2 < t, resource(R).
in_window(R, S, E, t) :- uses(R, t), not used_before(R, t), reserved(R, S, E),
                        #sum { C, T2 : step_cost(C, T2), T2 < t } < E,
                        #sum { C, T2 : step_cost(C, T2), T2 <= t } > S.
waits_for(R, E, t) :- in_window(R, _, E, t), not in_window(R, _, E2, t) : reserved(R, _, E2), E2 > E.
waited(t) :- waits_for(_, _, t).
% one wait per step, until the latest of the windows it waits for there
step_wait(t, E) :- waited(t), E = #max { E2 : waits_for(_, E2, t) }.
#minimize { E, t, wait : step_wait(t, E) ; -C, T2, t, wait : step_wait(t, _), step_cost(C, T2), T2 < t }.
% a wait after another takes up the first: both end at the second's window's end, E2 - T2 in all
after_wait(T1, t) :- waited(t), waited(T1), T1 < t, #count { T3 : waited(T3), T1 < T3, T3 < t } = 0.
#minimize { -E, T1, t, absorbed : after_wait(T1, t), step_wait(T1, E) ;
            C, T2, T1, t, absorbed : after_wait(T1, t), step_cost(C, T2), T2 < T1 }.
% what is done before a wait is done while waiting (E - T): of plans as cheap, the one with the fewest
% actions, not one that fills the wait with errands of no use
#minimize { 1@-1, t : occurs(A, t), A != noop, reservations }.

#program observe(t).

% update: what the robot observed in state t overrides what it expected
holds(F, t) :- obs(F, t).
nholds(F, t) :- obs_not(F, t).
read_battery(t) :- obs(battery(_), t).

#program check(t).

#external query(t).
:- query(t), goal(F), not holds(F, t).
:- query(t), goal_not(F), holds(F, t).
