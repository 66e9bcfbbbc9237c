"""Typing interface (.pyi) of the compiled kinoplan._core.lattice (the Python-facing module is
kinoplan.lattice)."""

from typing import List, Optional, Tuple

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
