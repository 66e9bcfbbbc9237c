"""Typing interface (.pyi) of kinoplan._core.systems (re-exported as kinoplan.systems)."""

from typing import List, Sequence, Tuple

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
    def jacobians(self, x: _Vector, u: _Vector) -> Tuple[np.ndarray, np.ndarray]:
        """(A, B) = (df/dx, df/du) at (x, u): closed form where available, else finite differences."""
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

class SimpleCar(_System):
    """The simple car (13.15): state (x, y, theta), action (u_s, u_phi).

    ``speeds`` is one of "continuous", "tricycle" (front-wheel drive, max_steer up to pi/2),
    "reeds_shepp" (u_s in {-max_speed, 0, max_speed}) or "dubins" (u_s in {0, max_speed}).
    """
    def __init__(
        self, wheelbase: float = 1.0, max_steer: float = 0.6, speeds: str = "continuous", max_speed: float = 1.0
    ) -> None: ...
    @property
    def wheelbase(self) -> float: ...
    @property
    def max_steer(self) -> float: ...
    @property
    def speeds(self) -> str: ...
    @property
    def minimum_turning_radius(self) -> float:
        """rho_min = L / tan(max_steer) (0 for a tricycle at max_steer = pi/2)."""

class DifferentialDrive(_System):
    """The differential drive: form "wheels" (13.16), action (u_l, u_r), or form
    "translate_rotate" (13.17), action (u_omega, u_psi)."""
    def __init__(
        self, wheel_radius: float = 1.0, axle_length: float = 1.0, form: str = "wheels", max_wheel_speed: float = 1.0
    ) -> None: ...
    @property
    def form(self) -> str: ...

class TrailerCar(_System):
    """A car pulling k trailers (13.19): state (x, y, theta_0, ..., theta_k), action (u_s, u_phi)."""
    def __init__(
        self,
        wheelbase: float = 1.0,
        max_steer: float = 0.6,
        hitch_lengths: Sequence[float] = (1.0,),
        max_speed: float = 1.0,
    ) -> None: ...
    @property
    def trailers(self) -> int:
        """Number k of trailers."""
    @property
    def hitch_lengths(self) -> List[float]: ...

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
