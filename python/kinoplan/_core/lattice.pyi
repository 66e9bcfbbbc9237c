"""Typing interface (.pyi) of the compiled kinoplan._core.lattice (the Python-facing module is
kinoplan.lattice)."""

from typing import Any, List, Optional, Tuple

import numpy as np
import numpy.typing as npt

from .curves import CurvePath
from .systems import SimpleCar

class MotionPrimitive:
    """One motion primitive: heading start_heading at a cell's centre to the cell offset away with
    heading end_heading."""

    @property
    def start_heading(self) -> int: ...
    @property
    def end_heading(self) -> int: ...
    @property
    def offset(self) -> Tuple[int, int]:
        """(dx, dy): the end cell relative to the start cell."""
    @property
    def length(self) -> float:
        """Arc length of the reference point (m)."""
    @property
    def cost(self) -> float:
        """Length, times the reverse cost when backward."""
    @property
    def reverse(self) -> bool: ...
    @property
    def poses(self) -> npt.NDArray[np.float64]:
        """(N, 3) poses relative to the start cell's centre."""
    @property
    def curve(self) -> Optional[CurvePath]:
        """The curve it follows from (0, 0, theta_k), or None (a file without kinoplan's block)."""

class Primitives:
    """Motion primitives for every heading of an (x, y, theta) lattice (Section 14.2.3)."""

    @staticmethod
    def generate(
        system: Optional[SimpleCar] = None,
        *,
        headings: int = 72,
        resolution: float = 0.1,
        turning_radius: Optional[float] = None,
        reverse: Optional[bool] = None,
        length: float = 0.0,
        max_heading_change: int = 0,
        reverse_cost: float = 2.0,
        short_length: float = 0.0,
    ) -> "Primitives":
        """The primitives of a lattice; ValueError for bad sizes or a heading count not a multiple of 4."""
    @staticmethod
    def load(path: str) -> "Primitives":
        """Reads a .mprim file; ValueError naming the file and field when it is malformed."""
    def save(self, path: str) -> None:
        """Writes SBPL's .mprim text and kinoplan's curve block."""
    @property
    def headings(self) -> int: ...
    @property
    def resolution(self) -> float: ...
    @property
    def turning_radius(self) -> float: ...
    @property
    def reverse(self) -> bool: ...
    @property
    def reverse_cost(self) -> float: ...
    def from_heading(self, k: int) -> List[MotionPrimitive]:
        """The primitives leaving heading k."""
    def heading_angle(self, k: int) -> float:
        """theta_k = 2 pi k / K."""
    def __len__(self) -> int: ...

class OccupancyGrid:
    """An occupancy grid (row 0 of ``occupied`` at the bottom; outside counts as occupied)."""

    def __init__(self, occupied: npt.ArrayLike, resolution: float, origin: npt.ArrayLike = ...) -> None: ...
    @staticmethod
    def load_pgm(path: str, resolution: float, origin: npt.ArrayLike = ..., free_threshold: float = 0.196,
                 negate: bool = False) -> "OccupancyGrid":
        """A ROS map_server PGM image."""
    @staticmethod
    def from_world(world: Any, lower: npt.ArrayLike, upper: npt.ArrayLike, resolution: float) -> "OccupancyGrid":
        """A World2D rasterised conservatively over [lower, upper]."""
    @property
    def width(self) -> int: ...
    @property
    def height(self) -> int: ...
    @property
    def resolution(self) -> float: ...
    @property
    def origin(self) -> npt.NDArray[np.float64]: ...
    @property
    def cells(self) -> npt.NDArray[np.uint8]:
        """(height, width), 1 = occupied, row 0 at the bottom."""
    def clearance(self, i: int, j: int) -> float:
        """Distance from cell (i, j)'s centre to the nearest occupied (or outside) cell's centre."""
    def footprint_free(self, robot: Any, pose: npt.ArrayLike) -> bool:
        """Whether the rigid robot at pose meets no occupied cell."""

class LatticePath:
    """The answer of MapPlanner.plan (true when solved)."""

    solved: bool
    message: str
    cost: float
    length: float
    analytic: bool
    expansions: int
    generated: int
    seconds: float
    @property
    def states(self) -> npt.NDArray[np.int32]:
        """(N, 3) lattice states (i, j, k)."""
    @property
    def poses(self) -> npt.NDArray[np.float64]:
        """(M, 3) poses in the map's frame."""
    @property
    def curves(self) -> List[CurvePath]: ...
    @property
    def improvements(self) -> List[Tuple[float, float, float]]:
        """(seconds, cost, weight) of each plan found."""
    def __bool__(self) -> bool: ...

class MapPlanner:
    """A motion-primitive lattice over an occupancy grid for a rigid robot: weighted A* or ARA*."""

    def __init__(self, grid: OccupancyGrid, primitives: Primitives, robot: Any, table_cells: int = 48,
                 grid_factor: int = 0) -> None: ...
    def plan(self, start: npt.ArrayLike, goal: npt.ArrayLike, *, weight: float = 1.0, time_limit: float = 10.0,
             anytime: bool = False, weight_step: float = 0.5, analytic_expansion: bool = True,
             goal_heading_tolerance: float = 0.0, max_expansions: int = 100000000) -> LatticePath:
        """The lattice path from the start's lattice state to the goal's (ValueError for bad input)."""
    def state_free(self, state: npt.ArrayLike) -> bool: ...
    @property
    def primitives(self) -> Primitives: ...
