"""Typing interface (.pyi) of kinoplan._core.systems (re-exported as kinoplan.systems)."""

from typing import List, Tuple

import numpy as np
import numpy.typing as npt

_Vector = npt.ArrayLike

class _System:
    @property
    def state_dim(self) -> int:
        """Dimension n of the state x."""
    @property
    def action_dim(self) -> int:
        """Dimension m of the action u."""
    @property
    def state_names(self) -> List[str]:
        """Names of the state coordinates, in the book's symbols."""
    @property
    def action_names(self) -> List[str]:
        """Names of the action coordinates."""
    @property
    def action_lower(self) -> np.ndarray:
        """Lower bounds of the action set U."""
    @property
    def action_upper(self) -> np.ndarray:
        """Upper bounds of the action set U."""
    @property
    def angle_mask(self) -> List[bool]:
        """For each state coordinate, whether it is an angle wrapped to (-pi, pi]."""
    def f(self, x: _Vector, u: _Vector) -> np.ndarray:
        """The state transition equation x' = f(x, u)."""
    def _simulate(
        self,
        x0: _Vector,
        controls: np.ndarray,
        durations: np.ndarray,
        integrator: str,
        step: float,
        reverse: bool,
        rtol: float,
        atol: float,
    ) -> Tuple[np.ndarray, np.ndarray, np.ndarray]: ...

class Unicycle(_System):
    """The simple unicycle (13.18): state (x, y, theta), action (u_s, u_omega)."""
    def __init__(self, max_speed: float = 1.0, max_turn_rate: float = 1.0) -> None: ...

class Pendulum(_System):
    """The pendulum with drag and thrust (13.65): state (theta, theta_dot), action u_f."""
    def __init__(
        self,
        length: float = 1.0,
        mass: float = 1.0,
        gravity: float = 9.81,
        drag: float = 0.0,
        max_thrust: float = ...,
    ) -> None: ...
    def energy(self, x: _Vector) -> float:
        """Mechanical energy m L^2 theta'^2 / 2 - m g L cos theta."""

class Integrators(_System):
    """Chain of integrators q^(order) = u in R^dim (Example 13.4), a linear system."""
    def __init__(self, order: int, dim: int = 1, u_max: float = 1.0) -> None: ...
    @property
    def order(self) -> int: ...
    @property
    def dim(self) -> int: ...
    @property
    def A(self) -> np.ndarray:
        """The matrix A of x' = Ax + Bu."""
    @property
    def B(self) -> np.ndarray:
        """The matrix B of x' = Ax + Bu."""
