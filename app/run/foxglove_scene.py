"""The run's world as Foxglove's 3D panel draws it (`foxglove.SceneUpdate` on `/scene`): doors coloured
open, closed or jammed, the people, the elevators' cabs, each robot's planned path and goal, and its
footprint (an entity in `base_link`, frame-locked, so it moves with the robot's tf).

Everything comes from the run's trace records and events, as the web view draws them (a served
simulation, which has neither, gives the same from the world's state: `record` and `observe`): a door is open
or closed as the robot believes (the trace's `doors`), jammed while a door_jam fault holds it or once
the robot has found it so; people are where the simulation has them (the trace's `people`); an
elevator's cab is where it was last called to or arrived at, and red while it is out of service.
Entities are sent when they change, each with no lifetime (kept until replaced).
"""

from __future__ import annotations

import math
from typing import Any

from foxglove import messages as fm

from app.run.foxglove_encode import BASE, MAP, frame, pose, timestamp
from hal.nav.costmap import CostmapConfig
from world.building import Building

COLOURS = {"open": (0.2, 0.75, 0.3, 0.9), "closed": (0.95, 0.6, 0.1, 0.9), "jammed": (0.85, 0.1, 0.1, 1.0),
           "person": (0.25, 0.45, 0.95, 0.9), "cab": (0.3, 0.8, 0.9, 0.5), "shaft": (0.5, 0.5, 0.55, 0.25),
           "out": (0.85, 0.1, 0.1, 0.6), "path": (0.1, 0.6, 1.0, 1.0), "goal": (1.0, 0.2, 0.6, 1.0),
           "robot": (0.95, 0.85, 0.1, 0.8), "label": (1.0, 1.0, 1.0, 1.0)}
DOOR_HEIGHT, DOOR_THICKNESS = 2.0, 0.1
PERSON_RADIUS, PERSON_HEIGHT = 0.25, 1.7
ROBOT_HEIGHT = 1.0


def colour(name: str) -> fm.Color:
    r, g, b, a = COLOURS[name]
    return fm.Color(r=r, g=g, b=b, a=a)


def label(text: str, x: float, y: float, z: float) -> fm.TextPrimitive:
    return fm.TextPrimitive(pose=pose(x, y, 0.0, z), billboard=True, font_size=14.0, scale_invariant=True,
                            color=colour("label"), text=text)


class WorldScene:
    """The scene's state, fed the trace's records and the run's events; each `update_*` gives the
    SceneUpdate for what changed (None when nothing did)."""

    def __init__(self, building: Building | None, robots: list[str]):
        self.building = building
        self.robots = robots
        self.several = len(robots) > 1
        self.doors: dict[str, str] = {}  # as believed
        self.jammed: set[str] = set()
        self.cabs: dict[str, str] = {}  # elevator -> the floor its cab is at
        self.out: set[str] = set()  # elevators out of service
        self.floors: dict[str, str] = {}  # robot -> its floor
        self.goals: dict[str, tuple[float, float]] = {}
        self.people: dict[str, list[Any]] = {}  # where each was last recorded
        self.paths: dict[str, list[list[float]]] = {}
        self._changed_doors: set[str] = set()
        self._changed_elevators: set[str] = set()
        self._changed_goals: set[str] = set()

    def elevation(self, floor: str) -> float:
        if self.building is None or floor not in self.building.floors:
            return 0.0
        return self.building.floors[floor].elevation

    # -- what happened -------------------------------------------------------------------

    def event(self, event: dict[str, Any]) -> None:
        kind = event.get("kind")
        if kind == "fault" and event.get("fault") == "door_jam" and event.get("door"):
            (self.jammed.add if event.get("event") == "start" else self.jammed.discard)(event["door"])
            self._changed_doors.add(event["door"])
        elif kind == "door_jammed" and event.get("door"):
            self.jammed.add(event["door"])
            self._changed_doors.add(event["door"])
        elif kind == "fault" and event.get("fault") == "elevator_out" and event.get("elevator"):
            (self.out.add if event.get("event") == "start" else self.out.discard)(event["elevator"])
            self._changed_elevators.add(event["elevator"])
        elif event.get("elevator") and event.get("floor") and (
                kind == "world" or kind == "hal" and event.get("command") == "call_elevator"):  # called, or arrived
            self.cabs[event["elevator"]] = str(event["floor"])
            self._changed_elevators.add(event["elevator"])
        elif kind == "nav" and event.get("robot") in self.robots:
            robot = event["robot"]
            if event.get("event") == "plan" and event.get("goal"):
                self.goals[robot] = (float(event["goal"][0]), float(event["goal"][1]))
                self._changed_goals.add(robot)
            elif event.get("event") in ("arrived", "failed", "cancelled") and robot in self.goals:
                del self.goals[robot]
                self._changed_goals.add(robot)

    def record(self, record: dict[str, Any]) -> None:
        for robot, where in record.get("poses", {}).items():
            self.floors[robot] = str(where[3])
        self.people.update(record.get("people", {}))
        self.paths.update(record.get("paths", {}))
        for door, state in record.get("doors", {}).items():
            self.doors[door] = state
            self._changed_doors.add(door)

    def observe(self, jammed: set[str], cabs: dict[str, str], out: set[str],
                goals: dict[str, tuple[float, float]]) -> None:
        """The world as a simulation has it, for a world without events (`bwi sim serve`): the
        doors jammed, where each elevator's cab is, the elevators out of service, each robot's goal;
        what differs from what was drawn is drawn at the next `update_world`."""
        self._changed_doors |= self.jammed ^ jammed
        self._changed_elevators |= {name for name in cabs.keys() | self.cabs.keys()
                                    if cabs.get(name) != self.cabs.get(name)} | (self.out ^ out)
        self._changed_goals |= {robot for robot in goals.keys() | self.goals.keys()
                                if goals.get(robot) != self.goals.get(robot)}
        self.jammed, self.cabs, self.out, self.goals = set(jammed), dict(cabs), set(out), dict(goals)

    # -- what is drawn -------------------------------------------------------------------

    def update_world(self, now: float, record: dict[str, Any]) -> fm.SceneUpdate | None:
        """Doors, elevators, goals that changed since the last update, and the people who moved in `record`."""
        entities = [self._door(name, now) for name in sorted(self._changed_doors) if self._known_door(name)]
        entities += [e for name in sorted(self._changed_elevators) for e in self._elevator(name, now)]
        entities += [self._person(name, where, now) for name, where in sorted(record.get("people", {}).items())]
        deletions = []
        for robot in sorted(self._changed_goals):
            if robot in self.goals:
                entities.append(self._goal(robot, now))
            else:
                deletions.append(fm.SceneEntityDeletion(timestamp=timestamp(now), id=f"goal/{robot}"))
        self._changed_doors.clear()
        self._changed_elevators.clear()
        self._changed_goals.clear()
        if not entities and not deletions:
            return None
        return fm.SceneUpdate(entities=entities, deletions=deletions)

    def update_paths(self, now: float, record: dict[str, Any]) -> fm.SceneUpdate | None:
        """The planned paths that changed in `record` (an empty one: the robot has none)."""
        paths = record.get("paths", {})
        if not paths:
            return None
        return fm.SceneUpdate(entities=[self._path(robot, points, now) for robot, points in sorted(paths.items())])

    def snapshot(self, now: float) -> fm.SceneUpdate:
        """Everything as it is now, for a viewer that joins late (the live server)."""
        entities = self._footprints()
        if self.building is not None:
            entities += [self._door(name, now) for name in sorted(self.building.doors)]
            entities += [e for name in sorted(self.building.elevators) for e in self._elevator(name, now)]
        entities += [self._person(name, where, now) for name, where in sorted(self.people.items())]
        entities += [self._path(robot, points, now) for robot, points in sorted(self.paths.items())]
        entities += [self._goal(robot, now) for robot in sorted(self.goals)]
        return fm.SceneUpdate(entities=entities)

    def at_start(self) -> fm.SceneUpdate:
        """What is drawn before the first tick: each robot's body (a cylinder of its footprint's radius,
        locked to its base_link) and the elevators' shafts (doors come with the robot's first beliefs)."""
        elevators = sorted(self.building.elevators) if self.building is not None else []
        shafts = [entity for name in elevators for entity in self._elevator(name, 0.0)]
        return fm.SceneUpdate(entities=self._footprints() + shafts)

    def _footprints(self) -> list[fm.SceneEntity]:
        radius = CostmapConfig().robot_radius
        return [fm.SceneEntity(
            timestamp=timestamp(0.0), frame_id=frame(robot, BASE, self.several), id=f"footprint/{robot}",
            frame_locked=True,
            cylinders=[fm.CylinderPrimitive(pose=pose(0.0, 0.0, 0.0, ROBOT_HEIGHT / 2),
                                            size=fm.Vector3(x=2 * radius, y=2 * radius, z=ROBOT_HEIGHT),
                                            bottom_scale=1.0, top_scale=1.0, color=colour("robot"))],
            arrows=[fm.ArrowPrimitive(pose=pose(0.0, 0.0, 0.0, ROBOT_HEIGHT + 0.05), shaft_length=radius,
                                      shaft_diameter=0.06, head_length=0.15, head_diameter=0.15,
                                      color=colour("robot"))],
            texts=[label(robot, 0.0, 0.0, ROBOT_HEIGHT + 0.4)]) for robot in self.robots]

    def _known_door(self, name: str) -> bool:
        return self.building is not None and name in self.building.doors

    def door_state(self, name: str) -> str:
        return "jammed" if name in self.jammed else self.doors.get(name, "closed")

    def _door(self, name: str, now: float) -> fm.SceneEntity:
        door = self.building.doors[name]
        (x1, y1), (x2, y2) = door.corners
        z = self.elevation(door.floor)
        state = self.door_state(name)
        middle = pose((x1 + x2) / 2, (y1 + y2) / 2, math.atan2(y2 - y1, x2 - x1), z + DOOR_HEIGHT / 2)
        cube = fm.CubePrimitive(pose=middle,
                                size=fm.Vector3(x=math.hypot(x2 - x1, y2 - y1), y=DOOR_THICKNESS, z=DOOR_HEIGHT),
                                color=colour(state))
        return fm.SceneEntity(timestamp=timestamp(now), frame_id=MAP, id=f"door/{name}", cubes=[cube],
                              metadata=[fm.KeyValuePair(key="state", value=state)])

    def _elevator(self, name: str, now: float) -> list[fm.SceneEntity]:
        if self.building is None or name not in self.building.elevators:
            return []
        entities = []
        for floor, stop in sorted(self.building.elevators[name].stops.items()):
            location = self.building.locations.get(stop.location)
            if location is None:
                continue
            xs, ys = [p[0] for p in location.polygon] or [location.centre[0]], \
                [p[1] for p in location.polygon] or [location.centre[1]]
            here = self.cabs.get(name) == floor
            look = "out" if name in self.out else "cab" if here else "shaft"
            z = self.elevation(floor)
            cube = fm.CubePrimitive(pose=pose((min(xs) + max(xs)) / 2, (min(ys) + max(ys)) / 2, 0.0, z + 1.1),
                                    size=fm.Vector3(x=max(max(xs) - min(xs), 0.5), y=max(max(ys) - min(ys), 0.5),
                                                    z=2.2), color=colour(look))
            entities.append(fm.SceneEntity(timestamp=timestamp(now), frame_id=MAP, id=f"elevator/{name}/{floor}",
                                           cubes=[cube], metadata=[fm.KeyValuePair(key="cab", value=look)]))
        return entities

    def _person(self, name: str, where: list[Any], now: float) -> fm.SceneEntity:
        x, y, floor = float(where[0]), float(where[1]), str(where[2])
        z = self.elevation(floor)
        body = fm.CylinderPrimitive(pose=pose(x, y, 0.0, z + PERSON_HEIGHT / 2),
                                    size=fm.Vector3(x=2 * PERSON_RADIUS, y=2 * PERSON_RADIUS, z=PERSON_HEIGHT),
                                    bottom_scale=1.0, top_scale=1.0, color=colour("person"))
        return fm.SceneEntity(timestamp=timestamp(now), frame_id=MAP, id=f"person/{name}", cylinders=[body],
                              texts=[label(name, x, y, z + PERSON_HEIGHT + 0.3)])

    def _path(self, robot: str, points: list[list[float]], now: float) -> fm.SceneEntity:
        z = self.elevation(self.floors.get(robot, "")) + 0.05
        line = fm.LinePrimitive(type=fm.LinePrimitiveLineType.LineStrip, pose=pose(0.0, 0.0), thickness=0.05,
                                points=[fm.Point3(x=float(p[0]), y=float(p[1]), z=z) for p in points],
                                color=colour("path"))
        return fm.SceneEntity(timestamp=timestamp(now), frame_id=MAP, id=f"path/{robot}",
                              lines=[line] if len(points) > 1 else [])

    def _goal(self, robot: str, now: float) -> fm.SceneEntity:
        x, y = self.goals[robot]
        z = self.elevation(self.floors.get(robot, ""))
        sphere = fm.SpherePrimitive(pose=pose(x, y, 0.0, z + 0.15), size=fm.Vector3(x=0.3, y=0.3, z=0.3),
                                    color=colour("goal"))
        return fm.SceneEntity(timestamp=timestamp(now), frame_id=MAP, id=f"goal/{robot}", spheres=[sphere])
