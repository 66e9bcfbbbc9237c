"""The built-in scenarios: classic, hard planning problems of Part IV, shipped as scenario files.

``names()`` lists them, ``get(name)`` loads one as a :class:`kinoplan.Scenario`. Several of them are
families with a parameter (``get("parallel_parking", clearance=0.4)``, ``get("forest", seed=7)``):
with parameters, ``get`` builds the scenario from its generator here instead of reading the
shipped file; without, it reads the file, which is what the generator makes with its defaults
(``scripts/make_scenarios`` rewrites the files and the pictures of docs/scenarios from these
generators; a test checks that they agree).

Each generator returns the scenario as a plain dict in the file format of docs/scenarios.md.
"""

from __future__ import annotations

import json
import math
import random
from importlib import resources
from pathlib import Path
from typing import Any, Callable, Dict, List

PI = math.pi
FORMAT = {"format": "kinoplan-scenario", "version": 1}


def _box(center, size, angle=0.0):
    return {"type": "box", "center": list(center), "size": list(size), "angle": angle}


def _circle(center, radius):
    return {"type": "circle", "center": list(center), "radius": radius}


def _polygon(vertices):
    return {"type": "polygon", "vertices": [list(v) for v in vertices]}


def _clean(value):
    """Rounds floats to 10 decimals (1.3000000000000003 -> 1.3) so that the files read well."""
    if isinstance(value, float):
        return round(value, 10)
    if isinstance(value, dict):
        return {k: _clean(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_clean(v) for v in value]
    return value


def _scenario(name, description, system, robot, world, start, goal, bounds, time_limit, tolerance=0.01):
    return _clean({**FORMAT, "name": name, "description": description, "system": system, "robot": robot, "world": world,
            "start": start, "goal": goal, "bounds": bounds, "time_limit": time_limit,
            "collision_tolerance": tolerance})


# The unit-size simple car (13.15) and the differential drive (13.16, a disc of diameter 1.2 by
# default) several scenarios share.
_CAR = {"type": "SimpleCar", "parameters": {"wheelbase": 1.0, "max_steer": 0.6, "speeds": "continuous", "max_speed": 1.0}}
_DRIVE = {"type": "DifferentialDrive",
          "parameters": {"wheel_radius": 0.2, "axle_length": 1.0, "form": "wheels", "max_wheel_speed": 5.0}}


def empty() -> Dict[str, Any]:
    """A simple car in an empty 20 x 20 square: the baseline every planner must solve at once."""
    return _scenario(
        "empty", "A simple car (13.15) in an empty 20 x 20 world, from the lower left corner facing east to the "
        "upper right corner facing north.",
        dict(_CAR),
        {"type": "default"},
        {"dimension": 2, "obstacles": []},
        [3.0, 3.0, 0.0],
        {"center": [17.0, 17.0, PI / 2], "tolerance": [0.5, 0.5, 0.25]},
        {"lower": [0.0, 0.0, -PI], "upper": [20.0, 20.0, PI]},
        5.0)


def bug_trap() -> Dict[str, Any]:
    """A Dubins car (no reverse) inside a C-shaped trap that opens away from the goal."""
    # Walls 1 thick around a cavity 9 deep and 7 high, open to the west. A forward-only U-turn at
    # full lock (radius 1 / tan 0.6 = 1.46, body 1.5 x 0.8 from the rear axle) sweeps from 1.86
    # below the rear axle's turning centre to 2.39 above it and 2.39 ahead: from the start below
    # the middle the car can turn inside and leave; a cavity 4 high would trap it for good.
    trap = [(5, 14.5), (15, 14.5), (15, 5.5), (5, 5.5), (5, 6.5), (14, 6.5), (14, 13.5), (5, 13.5)]
    return _scenario(
        "bug_trap", "The bug trap: a Dubins car (13.15 with u_s in {0, 1}) starts inside a C-shaped obstacle "
        "facing its closed end; the goal lies behind the trap. Greedy, metric-driven growth toward the goal "
        "keeps hitting the closed end (Section 14.4.3 on the choice of metric).",
        {"type": "SimpleCar", "parameters": {"wheelbase": 1.0, "max_steer": 0.6, "speeds": "dubins",
                                             "max_speed": 1.0}},
        {"type": "default"},
        {"dimension": 2, "obstacles": [_polygon(trap)]},
        [9.5, 9.0, 0.0],
        {"center": [18.0, 10.0, 0.0], "tolerance": [0.5, 0.5, "inf"]},
        {"lower": [0.0, 0.0, -PI], "upper": [20.0, 20.0, PI]},
        10.0)


def narrow_corridor(width: float = 1.6) -> Dict[str, Any]:
    """A differential drive (a disc of diameter 1.2) through a 10 m long corridor of the given width."""
    if not width > 0:
        raise ValueError("narrow_corridor: width must be positive")
    half = width / 2
    low, high = 6.0 - half, 6.0 + half
    return _scenario(
        "narrow_corridor", f"A differential drive (13.16), a disc of diameter 1.2, must pass a corridor {width:g} wide "
        "and 10 long through a wall: the narrow passage that uniform sampling rarely hits.",
        dict(_DRIVE),
        {"type": "default"},
        {"dimension": 2, "obstacles": [_box([15.0, low / 2], [10.0, low]),
                                       _box([15.0, (high + 12.0) / 2], [10.0, 12.0 - high])]},
        [3.0, 6.0, 0.0],
        {"center": [27.0, 6.0, 0.0], "tolerance": [0.5, 0.5, "inf"]},
        {"lower": [0.0, 0.0, -PI], "upper": [30.0, 12.0, PI]},
        10.0)


# Car geometry shared by the parking scenarios: a 4.4 x 1.8 body with the rear axle 0.9 from its
# back, wheelbase 2.6 (minimum turning radius 2.6 / tan 0.6 = 3.80).
_CAR_LENGTH, _CAR_WIDTH, _REAR_OVERHANG, _WHEELBASE = 4.4, 1.8, 0.9, 2.6
_CURB_GAP = 0.2  # parked cars stand this far from the curb at y = 0
_TRAILER_BACK, _TRAILER_FRONT, _HITCH = 0.8, 1.6, 3.0  # trailer body about its axle; hitch length d_1


def parallel_parking(clearance: float = 1.2, trailer: bool = False) -> Dict[str, Any]:
    """Parallel parking between two parked cars (Implementation 15, L2777); with ``trailer``, the car pulls one
    trailer (13.19). ``clearance`` is the total free length of the slot beyond the vehicle's length."""
    if not clearance > 0:
        raise ValueError("parallel_parking: clearance must be positive")
    car_body = _box([_CAR_LENGTH / 2 - _REAR_OVERHANG, 0.0], [_CAR_LENGTH, _CAR_WIDTH])
    lane_y = _CURB_GAP + _CAR_WIDTH / 2  # centre line of the parking lane
    if trailer:
        trailer_body = _box([(_TRAILER_FRONT - _TRAILER_BACK) / 2, 0.0], [_TRAILER_FRONT + _TRAILER_BACK, _CAR_WIDTH])
        # From the car's front bumper to the trailer's back: car front, axle, hitch, trailer axle, trailer back.
        vehicle = (_CAR_LENGTH - _REAR_OVERHANG) + _HITCH + _TRAILER_BACK
        rear_extent = _HITCH + _TRAILER_BACK  # from the car's rear axle back to the trailer's back
    else:
        vehicle = _CAR_LENGTH
        rear_extent = _REAR_OVERHANG
    slot_start = 14.0
    slot_end = slot_start + vehicle + clearance
    world_length = slot_end + 14.0
    parked = [_box([slot_start - _CAR_LENGTH / 2, lane_y], [_CAR_LENGTH, _CAR_WIDTH]),
              _box([slot_end + _CAR_LENGTH / 2, lane_y], [_CAR_LENGTH, _CAR_WIDTH])]
    curb = _box([world_length / 2, -0.5], [world_length, 1.0])
    far_side = _box([world_length / 2, 9.5], [world_length, 1.0])
    goal_x = slot_start + clearance / 2 + rear_extent
    street_y = lane_y + _CAR_WIDTH + 1.2
    start_x = slot_end + 3.0 + _REAR_OVERHANG
    if trailer:
        system = {"type": "TrailerCar", "parameters": {"wheelbase": _WHEELBASE, "max_steer": 0.6,
                                                       "hitch_lengths": [_HITCH], "max_speed": 1.0}}
        robot = {"type": "trailer_chain", "car": car_body, "trailers": [trailer_body]}
        start = [start_x, street_y, 0.0, 0.0]
        goal = {"center": [goal_x, lane_y, 0.0, 0.0], "tolerance": [0.3, 0.15, 0.1, 0.1]}
        bounds = {"lower": [0.0, 0.0, -PI, -PI], "upper": [world_length, 9.0, PI, PI]}
        name = "parallel_parking_trailer"
    else:
        system = {"type": "SimpleCar", "parameters": {"wheelbase": _WHEELBASE, "max_steer": 0.6,
                                                      "speeds": "reeds_shepp", "max_speed": 1.0}}
        robot = {"type": "rigid", "body": car_body}
        start = [start_x, street_y, 0.0]
        goal = {"center": [goal_x, lane_y, 0.0], "tolerance": [0.3, 0.15, 0.1]}
        bounds = {"lower": [0.0, 0.0, -PI], "upper": [world_length, 9.0, PI]}
        name = "parallel_parking"
    what = "a car pulling one trailer (13.19)" if trailer else "a Reeds-Shepp car (13.15, gears -1, 0, 1)"
    return _scenario(
        name, f"Parallel parking (Implementation 15): {what} parks between two parked cars along a curb; the slot "
        f"is {clearance:g} longer than the vehicle (get(..., clearance=...) changes it).",
        system, robot, {"dimension": 2, "obstacles": [curb, far_side] + parked}, start, goal, bounds,
        30.0 if trailer else 10.0)


def forest(seed: int = 1, count: int = 60) -> Dict[str, Any]:
    """A simple car crossing a seeded forest of random discs (the file keeps the generator and its seed)."""
    return _scenario(
        "forest", f"A simple car crosses a 40 x 40 forest of {count} random discs (radii 0.5 to 1.5, seed {seed}; "
        "get('forest', seed=...) draws another).",
        dict(_CAR),
        {"type": "default"},
        {"dimension": 2, "obstacles": [{"type": "random_circles", "count": count, "radius": [0.5, 1.5],
                                        "region": {"lower": [1.0, 1.0], "upper": [39.0, 39.0]}, "seed": seed,
                                        "keep_clear": [{"center": [3.0, 3.0], "radius": 3.0},
                                                       {"center": [37.0, 37.0], "radius": 3.0}]}]},
        [3.0, 3.0, PI / 4],
        {"center": [37.0, 37.0, PI / 4], "tolerance": [1.0, 1.0, "inf"]},
        {"lower": [0.0, 0.0, -PI], "upper": [40.0, 40.0, PI]},
        10.0)


def second_order_car(seed: int = 2, count: int = 30) -> Dict[str, Any]:
    """The second-order car (speed and steering angle as states) crosses a seeded forest and stops."""
    return _scenario(
        "second_order_car", f"A car whose speed and steering angle are states (the simple car with integrators, "
        f"Section 13.2.4) starts at rest, crosses a 30 x 30 forest of {count} random discs (seed {seed}) and comes "
        "to a stop (speed at most 0.25) in the far corner.",
        {"type": "SecondOrderCar", "parameters": {"wheelbase": 1.0, "max_steer": 0.6, "max_speed": 1.0,
                                                  "max_acceleration": 0.5, "max_steer_rate": 1.0}},
        {"type": "default"},
        {"dimension": 2, "obstacles": [{"type": "random_circles", "count": count, "radius": [0.5, 1.5],
                                        "region": {"lower": [1.0, 1.0], "upper": [29.0, 29.0]}, "seed": seed,
                                        "keep_clear": [{"center": [3.0, 3.0], "radius": 3.0},
                                                       {"center": [27.0, 27.0], "radius": 3.0}]}]},
        [3.0, 3.0, PI / 4, 0.0, 0.0],
        {"center": [27.0, 27.0, PI / 4, 0.0, 0.0], "tolerance": [1.0, 1.0, "inf", 0.25, "inf"]},
        {"lower": [0.0, 0.0, -PI, -1.0, -0.6], "upper": [30.0, 30.0, PI, 1.0, 0.6]},
        20.0)


def maze(seed: int = 3, cells: int = 8) -> Dict[str, Any]:
    """A differential drive in a perfect maze of cells x cells (depth-first carving, seeded)."""
    if not (2 <= cells <= 40):
        raise ValueError("maze: cells must be in [2, 40]")
    size, wall = 3.0, 0.3
    rng = random.Random(seed)
    # Passages between cells: open[(a, b)] for neighbouring cells a, b (a < b).
    visited = {(0, 0)}
    stack = [(0, 0)]
    passages = set()
    while stack:
        i, j = stack[-1]
        neighbours = [(i + di, j + dj) for di, dj in ((1, 0), (-1, 0), (0, 1), (0, -1))
                      if 0 <= i + di < cells and 0 <= j + dj < cells and (i + di, j + dj) not in visited]
        if not neighbours:
            stack.pop()
            continue
        nxt = rng.choice(neighbours)
        passages.add(tuple(sorted(((i, j), nxt))))
        visited.add(nxt)
        stack.append(nxt)
    walls: List[Dict[str, Any]] = []
    extent = cells * size
    # Outer walls, then the inner walls where no passage was carved.
    walls += [_box([extent / 2, 0.0], [extent + wall, wall]), _box([extent / 2, extent], [extent + wall, wall]),
              _box([0.0, extent / 2], [wall, extent + wall]), _box([extent, extent / 2], [wall, extent + wall])]
    for i in range(cells):
        for j in range(cells):
            if i + 1 < cells and ((i, j), (i + 1, j)) not in passages:  # wall at x = (i + 1) size
                walls.append(_box([(i + 1) * size, (j + 0.5) * size], [wall, size + wall]))
            if j + 1 < cells and ((i, j), (i, j + 1)) not in passages:  # wall at y = (j + 1) size
                walls.append(_box([(i + 0.5) * size, (j + 1) * size], [size + wall, wall]))
    centre = lambda k: (k + 0.5) * size  # noqa: E731
    return _scenario(
        "maze", f"A differential drive (a disc of diameter 1.2) in a {cells} x {cells} perfect maze of 3 m cells "
        f"(depth-first carving, seed {seed}): from one corner cell to the opposite one.",
        dict(_DRIVE),
        {"type": "default"},
        {"dimension": 2, "obstacles": walls},
        [centre(0), centre(0), 0.0],
        {"center": [centre(cells - 1), centre(cells - 1), 0.0], "tolerance": [0.6, 0.6, "inf"]},
        {"lower": [0.0, 0.0, -PI], "upper": [extent, extent, PI]},
        20.0)


def _polygons_world() -> List[Dict[str, Any]]:
    """The obstacles of point_mass_polygons and point_mass_jerk."""
    return [
        _polygon([(4, 2), (8, 2), (8, 3), (5, 3), (5, 7), (4, 7)]),           # an L
        _polygon([(10, 6), (14, 5), (12, 9)]),                                 # a triangle
        _polygon([(2, 10), (7, 10), (7, 14), (6, 14), (6, 11), (3, 11), (3, 14), (2, 14)]),  # a U
        _polygon([(14, 12), (17, 12), (18, 15), (15.5, 17), (13, 15)]),       # a pentagon
        _polygon([(9, 13), (11, 13), (11, 19), (9, 19)]),                     # a slab
        _box([15.0, 2.5], [2.0, 3.0], 0.5),
    ]


def point_mass_polygons() -> Dict[str, Any]:
    """A point mass (two double integrators) among polygons (Implementation 11, L2773)."""
    obstacles = _polygons_world()
    return _scenario(
        "point_mass_polygons", "A point mass in the plane, two independent double integrators (Example 13.4 with "
        "k = 2, n = 2; Implementation 11), a disc of radius 0.3 among polygons, from rest to rest with speeds "
        "bounded by 2 per axis (phase constraints, Section 14.1.3).",
        {"type": "Integrators", "parameters": {"order": 2, "dim": 2, "u_max": 1.0}},
        {"type": "translating", "body": _circle([0.0, 0.0], 0.3)},
        {"dimension": 2, "obstacles": obstacles},
        [1.5, 1.5, 0.0, 0.0],
        {"center": [18.5, 18.5, 0.0, 0.0], "tolerance": [0.5, 0.5, 0.5, 0.5]},
        {"lower": [0.0, 0.0, -2.0, -2.0], "upper": [20.0, 20.0, 2.0, 2.0]},
        10.0)


def point_mass_jerk() -> Dict[str, Any]:
    """The triple integrator (a jerk-limited point mass, Exercise 2 of Chapter 14) among the polygons of
    point_mass_polygons."""
    return _scenario(
        "point_mass_jerk", "The world of point_mass_polygons for the triple integrator (q''' = u per axis, "
        "|u_i| <= 1; Exercise 2 of Chapter 14): a disc of radius 0.3 among polygons, from rest to rest with speeds "
        "and accelerations bounded by 2 per axis.",
        {"type": "Integrators", "parameters": {"order": 3, "dim": 2, "u_max": 1.0}},
        {"type": "translating", "body": _circle([0.0, 0.0], 0.3)},
        {"dimension": 2, "obstacles": _polygons_world()},
        [1.5, 1.5, 0.0, 0.0, 0.0, 0.0],
        {"center": [18.5, 18.5, 0.0, 0.0, 0.0, 0.0], "tolerance": [0.5, 0.5, 0.5, 0.5, 0.5, 0.5]},
        {"lower": [0.0, 0.0, -2.0, -2.0, -2.0, -2.0], "upper": [20.0, 20.0, 2.0, 2.0, 2.0, 2.0]},
        20.0)


def spacecraft_boxes() -> Dict[str, Any]:
    """A 3-D rigid body with six thrusters among boxes (Implementation 12, L2774)."""
    thrusters = [
        {"position": [0, 0, 0], "direction": [1, 0, 0], "max_force": 1.0},
        {"position": [0, 0, 0], "direction": [0, 1, 0], "max_force": 1.0},
        {"position": [0, 0, 0], "direction": [0, 0, 1], "max_force": 1.0},
        {"position": [1, 0, 0], "direction": [0, 1, 0], "max_force": 0.5},  # yaw couple (with the y thruster)
        {"position": [1, 0, 0], "direction": [0, 0, 1], "max_force": 0.5},  # pitch
        {"position": [0, 0.5, 0], "direction": [0, 0, 1], "max_force": 0.5},  # roll
    ]
    mass, size = 10.0, (2.0, 1.0, 1.0)
    inertia = [mass / 12 * (size[1] ** 2 + size[2] ** 2), mass / 12 * (size[0] ** 2 + size[2] ** 2),
               mass / 12 * (size[0] ** 2 + size[1] ** 2)]
    # Two walls across the x axis, each with a window, and a few floating blocks.
    obstacles = [
        {"type": "box", "center": [7.0, 4.0, 10.0], "size": [1.0, 8.0, 20.0]},
        {"type": "box", "center": [7.0, 16.0, 10.0], "size": [1.0, 8.0, 20.0]},
        {"type": "box", "center": [7.0, 10.0, 3.5], "size": [1.0, 4.0, 7.0]},
        {"type": "box", "center": [7.0, 10.0, 16.5], "size": [1.0, 4.0, 7.0]},
        {"type": "box", "center": [13.0, 10.0, 4.0], "size": [1.0, 20.0, 8.0]},
        {"type": "box", "center": [13.0, 10.0, 16.0], "size": [1.0, 20.0, 8.0]},
        {"type": "box", "center": [13.0, 3.5, 10.0], "size": [1.0, 7.0, 4.0]},
        {"type": "box", "center": [13.0, 16.5, 10.0], "size": [1.0, 7.0, 4.0]},
        {"type": "sphere", "center": [10.0, 6.0, 12.0], "radius": 1.5},
        {"type": "cylinder", "center": [16.5, 12.0, 10.0], "radius": 1.0, "length": 12.0},
    ]
    inf = "inf"
    return _scenario(
        "spacecraft_boxes", "A spacecraft, a 3-D rigid body (Section 13.3.3, Implementation 12) of 10 kg shaped as a "
        "2 x 1 x 1 box, with six body-fixed reversible thrusters, flies through the windows of two walls. "
        "State (p, v, h, omega) as (13.104) with the quaternion h scalar first.",
        {"type": "RigidBody3D", "parameters": {"mass": mass, "inertia": inertia, "thrusters": thrusters,
                                               "bidirectional": True}},
        {"type": "default"},
        {"dimension": 3, "obstacles": obstacles},
        [2.0, 10.0, 10.0, 0, 0, 0, 1.0, 0, 0, 0, 0, 0, 0],
        {"center": [18.0, 10.0, 10.0, 0, 0, 0, 1.0, 0, 0, 0, 0, 0, 0],
         "tolerance": [1.0, 1.0, 1.0, 0.5, 0.5, 0.5, inf, inf, inf, inf, 0.5, 0.5, 0.5]},
        {"lower": [0.0, 0.0, 0.0, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1],
         "upper": [20.0, 20.0, 20.0, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1]},
        30.0, 0.02)


def two_link_arm() -> Dict[str, Any]:
    """The two-link manipulator of Example 13.13 with obstacles in its workspace."""
    return _scenario(
        "two_link_arm", "The two-link manipulator of Example 13.13 (dynamics (13.161), corrected) moves from the "
        "stretched pose to a folded one around three obstacles in its workspace; x = (theta1, theta2, theta1', "
        "theta2'), theta2 relative to link 1.",
        {"type": "TwoLinkArm", "parameters": {"d1": 1.0, "l1": 0.5, "l2": 0.5, "m1": 1.0, "m2": 1.0, "I1": 0.1,
                                              "I2": 0.1, "gravity": 9.81, "max_torque": 30.0}},
        {"type": "default"},
        {"dimension": 2, "obstacles": [_circle([1.3, 0.9], 0.3), _box([-1.0, 1.0], [0.5, 0.5], 0.3),
                                       _circle([0.4, -1.4], 0.25)]},
        [0.0, 0.0, 0.0, 0.0],
        {"center": [2.2, -1.2, 0.0, 0.0], "tolerance": [0.1, 0.1, 0.5, 0.5]},
        {"lower": [-PI, -PI, -4.0, -4.0], "upper": [PI, PI, 4.0, 4.0]},
        10.0)


#: The generators of the built-in scenarios, by name.
GENERATORS: Dict[str, Callable[..., Dict[str, Any]]] = {
    "empty": empty,
    "bug_trap": bug_trap,
    "narrow_corridor": narrow_corridor,
    "parallel_parking": parallel_parking,
    "parallel_parking_trailer": lambda clearance=1.2: parallel_parking(clearance, trailer=True),
    "forest": forest,
    "second_order_car": second_order_car,
    "maze": maze,
    "point_mass_polygons": point_mass_polygons,
    "point_mass_jerk": point_mass_jerk,
    "spacecraft_boxes": spacecraft_boxes,
    "two_link_arm": two_link_arm,
}


def data_directory() -> Path:
    """The folder of the shipped scenario files (inside the installed package)."""
    return Path(str(resources.files("kinoplan"))) / "data" / "scenarios"


def names() -> List[str]:
    """Names of the built-in scenarios, sorted."""
    return sorted(p.stem for p in data_directory().glob("*.json") if p.stem != "schema")


def generate(name: str, **params: Any) -> Dict[str, Any]:
    """The scenario dict of built-in `name` made by its generator with `params`."""
    if name not in GENERATORS:
        raise ValueError(f"scenarios.get: unknown scenario '{name}' (built-in: {', '.join(sorted(GENERATORS))})")
    try:
        return GENERATORS[name](**params)
    except TypeError as e:
        raise TypeError(f"scenarios.get: {name}: {e}") from None


def get(name: str, **params: Any):
    """The built-in scenario `name` as a :class:`kinoplan.Scenario`; with parameters (clearance=, seed=,
    count=, cells=, width=, as each scenario offers), made by its generator."""
    from . import Scenario  # the package imports this module first

    if not params:
        if name not in names():
            raise ValueError(f"scenarios.get: unknown scenario '{name}' (built-in: {', '.join(names())})")
        return Scenario.load(data_directory() / f"{name}.json")
    return Scenario.from_json(json.dumps(generate(name, **params)), source=f"<scenarios.get('{name}')>")
