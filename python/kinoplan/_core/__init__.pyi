"""Typing interface (.pyi) of the compiled extension kinoplan._core."""

from . import curves as curves
from . import lattice as lattice
from . import feedback as feedback
from . import games as games
from . import systems as systems

__version__: str

def version() -> str:
    """The C++ library version."""

# ---- worlds, robots, goals, validity checking, scenarios (issue 5) ------------------------------

from os import PathLike
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
from numpy.typing import ArrayLike

class ScenarioError(ValueError):
    """A malformed scenario: "<file>: <field>: <reason>"."""

class World2D:
    """A planar world W = R^2 of polygons (convex or not), circles and oriented boxes (FCL, dynamic AABB tree)."""

    def __init__(self) -> None: ...
    def add_polygon(self, vertices: ArrayLike) -> int:
        """Adds a simple polygon (n, 2), either orientation; returns its index."""
    def add_circle(self, center: ArrayLike, radius: float) -> int:
        """Adds a disc; returns its index."""
    def add_box(self, center: ArrayLike, size: ArrayLike, angle: float = 0.0) -> int:
        """Adds a rectangle of full extents size rotated by angle about its centre; returns its index."""
    @property
    def obstacles(self) -> List[Dict[str, Any]]:
        """The obstacles as dicts {'type': 'circle' | 'box' | 'polygon', ...}."""
    def __len__(self) -> int: ...

class World3D:
    """A spatial world of boxes, spheres, cylinders and triangle meshes (OBJ/STL)."""

    def __init__(self) -> None: ...
    def add_box(self, center: ArrayLike, size: ArrayLike, rotation: Optional[ArrayLike] = None) -> int:
        """rotation: a 3 x 3 matrix or a quaternion (a, b, c, d), scalar first."""
    def add_sphere(self, center: ArrayLike, radius: float) -> int: ...
    def add_cylinder(self, center: ArrayLike, radius: float, length: float, rotation: Optional[ArrayLike] = None) -> int:
        """A cylinder centred at center, its axis the rotated z axis."""
    def add_mesh(self, path_or_vertices: Union[str, PathLike, ArrayLike], triangles: Optional[ArrayLike] = None) -> int:
        """A triangle mesh from an OBJ or STL file, or from vertices (n, 3) and triangles (m, 3)."""
    @property
    def obstacles(self) -> List[Dict[str, Any]]: ...
    def __len__(self) -> int: ...

class Robot:
    """The robot's geometry attached to the system's configuration."""

    @staticmethod
    def circle(radius: float) -> Robot:
        """A disc centred on the robot's origin."""
    @staticmethod
    def box(size: ArrayLike) -> Robot:
        """A rectangle (2 entries) or a box (3 entries) centred on the robot's origin."""
    @staticmethod
    def polygon(vertices: ArrayLike) -> Robot:
        """A polygon in the robot frame (convex or not)."""
    @staticmethod
    def sphere(radius: float) -> Robot:
        """A sphere (spatial robots)."""
    @staticmethod
    def translating(body: Union[Robot, Dict[str, Any]]) -> Robot:
        """A body that translates without turning: configuration (x, y)."""
    @staticmethod
    def trailer_chain(car: Union[Robot, Dict[str, Any]], trailers: Sequence[Union[Robot, Dict[str, Any]]],
                      hitch_lengths: Sequence[float]) -> Robot:
        """A car body and one body per trailer, each in its own axle frame (13.19)."""
    @staticmethod
    def planar_arm(links: Sequence[Union[Robot, Dict[str, Any]]], link_lengths: Sequence[float],
                   base: ArrayLike = ..., base_angle: float = 0.0) -> Robot:
        """One body per link, each in its joint frame; relative joint angles."""
    @staticmethod
    def default(system: Any) -> Robot:
        """The system's natural shape (docs/scenarios.md)."""
    @property
    def dimension(self) -> int: ...
    @property
    def linkage(self) -> str:
        """'rigid', 'translating', 'trailer_chain', 'planar_arm' or 'rigid_3d'."""
    @property
    def bodies(self) -> List[Dict[str, Any]]:
        """The shapes of the bodies (planar) or of the body's parts (spatial), in their own frames."""
    def poses(self, q: ArrayLike) -> np.ndarray:
        """The pose (x, y, theta) of every body at configuration q, shape (bodies, 3)."""

class Goal:
    """A goal region X_G: a metric ball (radius) or a per-coordinate box (tolerance; inf = free)."""

    def __init__(self, center: ArrayLike, radius: Optional[float] = None, tolerance: Optional[ArrayLike] = None,
                 system: Any = None, angles: Optional[Sequence[bool]] = None) -> None: ...
    def contains(self, x: ArrayLike) -> bool: ...
    def distance(self, x: ArrayLike) -> float:
        """0 inside; outside, the distance beyond the ball or the largest excess over the tolerance."""
    @property
    def center(self) -> np.ndarray: ...
    @property
    def radius(self) -> Optional[float]: ...
    @property
    def tolerance(self) -> Optional[np.ndarray]: ...
    def to_dict(self) -> Dict[str, Any]: ...

GoalLike = Union[Goal, Dict[str, Any]]

class TrajectoryValidity:
    """Result of trajectory_valid; truthy when valid."""

    valid: bool
    first_invalid_time: float
    def __bool__(self) -> bool: ...

class ValidityChecker:
    """X_free: state bounds, phase constraints h_i(x) <= 0, and collision of the robot at kappa(x);
    segments by bisection with a clearance certificate (no point deeper than tolerance / 2)."""

    state_dim: int
    def __init__(self, world: Union[World2D, World3D], system: Any, robot: Optional[Robot] = None,
                 phase_constraints: Optional[Sequence[Callable[[np.ndarray], float]]] = None,
                 tolerance: float = 0.01,
                 bounds: Optional[Union[Tuple[ArrayLike, ArrayLike], Dict[str, ArrayLike]]] = None) -> None: ...
    def is_valid(self, x: ArrayLike) -> bool: ...
    def satisfies_constraints(self, x: ArrayLike) -> bool: ...
    def clearance(self, x: ArrayLike) -> float: ...
    def is_valid_many(self, X: ArrayLike) -> np.ndarray: ...
    def clearance_many(self, X: ArrayLike) -> np.ndarray: ...
    def segment_valid(self, x0: ArrayLike, x1: ArrayLike) -> bool: ...
    def trajectory_valid(self, trajectory: Any) -> TrajectoryValidity: ...

class Scenario:
    """A planning problem (Formulation 14.1); files as in docs/scenarios.md."""

    name: str
    description: str
    goal: Goal
    time_limit: Optional[float]
    collision_tolerance: float
    def __init__(self, system: Any, world: Union[World2D, World3D], robot: Optional[Robot], start: ArrayLike,
                 goal: GoalLike, bounds: Union[Tuple[ArrayLike, ArrayLike], Dict[str, ArrayLike]], name: str = "",
                 description: str = "", time_limit: Optional[float] = None, collision_tolerance: float = 0.01) -> None: ...
    @staticmethod
    def load(path: Union[str, PathLike]) -> Scenario: ...
    @staticmethod
    def from_json(text: str, source: str = "<string>") -> Scenario: ...
    def save(self, path: Union[str, PathLike]) -> None: ...
    def to_json(self) -> str: ...
    @property
    def system(self) -> Any: ...
    @property
    def system_type(self) -> str: ...
    @property
    def world(self) -> Union[World2D, World3D]: ...
    @property
    def robot(self) -> Robot: ...
    @property
    def start(self) -> np.ndarray: ...
    @property
    def bounds(self) -> Tuple[np.ndarray, np.ndarray]: ...
    @property
    def dimension(self) -> int: ...
    def configuration(self, x: ArrayLike) -> np.ndarray:
        """kappa(x): the configuration the robot's bodies are placed from."""
    def checker(self, phase_constraints: Optional[Sequence[Callable[[np.ndarray], float]]] = None) -> ValidityChecker: ...

def builtin_scenario_directory() -> str: ...

def planner_names() -> List[str]:
    """The planner names kinoplan.plan accepts."""
    ...
def _planner_option_names() -> List[str]: ...
def _plan(scenario: Scenario, planner: str, seed: int, time_limit: float, options: Dict[str, Any],
          progress: Optional[Callable[[Dict[str, Any]], None]], system: Any = None) -> Dict[str, Any]: ...
