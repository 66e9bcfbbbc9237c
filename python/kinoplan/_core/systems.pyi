"""Typing interface (.pyi) of kinoplan._core.systems (re-exported as kinoplan.systems)."""

from typing import List, Optional, Sequence, Tuple, Union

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

# --- Section 13.3: Newton-Euler models ----------------------------------------------------------

class LunarLander(_System):
    """The lunar lander (Example 13.7): state (q1, q2, q1_dot, q2_dot), q2 up; binary thrusters
    (u_l, u_r, u_u) in {0, 1}^3 (|U| = 8):
    q1'' = (u_l f_left - u_r f_right) / mass, q2'' = u_u f_up / mass - gravity ((13.58)-(13.59))."""
    def __init__(self, mass: float, f_left: float, f_right: float, f_up: float, gravity: float = 1.622) -> None: ...
    @property
    def mass(self) -> float: ...
    @property
    def f_left(self) -> float: ...
    @property
    def f_right(self) -> float: ...
    @property
    def f_up(self) -> float: ...
    @property
    def gravity(self) -> float: ...
    @property
    def discrete_actions(self) -> List[np.ndarray]:
        """The 8 actions of the finite action set U."""
    def energy(self, x: _Vector) -> float:
        """Mechanical energy m (q1_dot^2 + q2_dot^2) / 2 + m g q2."""

class PlanarRigidBody(_System):
    """The rigid body in the plane (13.109): state (p1, p2, theta, v1, v2, omega), action (F1, F2, N),
    p'' = F / mass, theta'' = N / inertia. force_frame "world": (F1, F2) in the inertial frame;
    "body": in the body frame, rotated by theta. |F1|, |F2| <= max_force, |N| <= max_torque."""
    def __init__(
        self,
        mass: float,
        inertia: float,
        max_force: float = 1.0,
        max_torque: float = 1.0,
        force_frame: str = "world",
    ) -> None: ...
    @property
    def mass(self) -> float: ...
    @property
    def inertia(self) -> float: ...
    @property
    def force_frame(self) -> str: ...
    def energy(self, x: _Vector) -> float:
        """Kinetic energy mass (v1^2 + v2^2) / 2 + inertia omega^2 / 2."""

_ThrusterSpec = Union[dict, Tuple[_Vector, _Vector, float]]

class RigidBody3D(_System):
    """A free-floating 3-D rigid body with body-fixed thrusters (Section 13.3.3, Implementation 16).

    State (p1, p2, p3, v1, v2, v3, a, b, c, d, omega1, omega2, omega3): centre of mass, its velocity,
    unit quaternion (scalar first, body to inertial), body-frame angular velocity. Action: one thrust
    per thruster in [0, max_force] ([-max_force, max_force] if bidirectional).
    """
    def __init__(
        self,
        mass: float,
        inertia: _Vector,
        thrusters: Sequence[_ThrusterSpec] = ...,
        bidirectional: bool = False,
    ) -> None:
        """inertia: 3x3 symmetric positive definite body-frame matrix, or the 3 principal moments.
        thrusters (at most 16): dicts {"position": [3], "direction": [3], "max_force": float} or
        tuples (position, direction, max_force), body frame, position relative to the centre of
        mass, direction non-zero (normalised). Raises ValueError naming e.g. thrusters[2].direction."""
    @property
    def mass(self) -> float: ...
    @property
    def inertia(self) -> np.ndarray: ...
    @property
    def thruster_count(self) -> int: ...
    @property
    def bidirectional(self) -> bool: ...
    def energy(self, x: _Vector) -> float:
        """Kinetic energy mass v.v / 2 + omega^T I omega / 2."""
    def angular_momentum_world(self, x: _Vector) -> np.ndarray:
        """Angular momentum about the centre of mass in the inertial frame, R(h) I omega."""
    def rotation(self, x: _Vector) -> np.ndarray:
        """The rotation matrix of the state's quaternion (body to inertial frame)."""
    def body_wrench(self, u: _Vector) -> Tuple[np.ndarray, np.ndarray]:
        """(force, moment) of the thrusters in the body frame."""

class SkiddingCar(_System):
    """The car with tire skidding (13.111)-(13.113) at constant speed s: state (x, y, theta, omega, v),
    action u_phi (front steering angle), tire forces opposing the slip angles (sign-corrected)."""
    def __init__(
        self,
        mass: float = 1460.0,
        inertia: float = 2170.0,
        c_f: float = 17000.0,
        c_r: float = 20000.0,
        a: float = 1.2,
        b: float = 1.5,
        speed: float = 27.0,
        max_steering: float = 0.5,
    ) -> None: ...
    @property
    def speed(self) -> float: ...
    def energy(self, x: _Vector) -> float:
        """Kinetic energy m (s^2 + v^2) / 2 + I omega^2 / 2."""
    def tire_forces(self, x: _Vector, u: _Vector) -> np.ndarray:
        """The lateral tire forces (f_f, f_r)."""

# --- Section 13.1.3: other velocity constraints -------------------------------------------------

class BoxPusher(_System):
    """Stable box pushing (Section 13.1.3): a forward-only simple car, state (x, y, theta), action
    (u_s, u_psi) in [0, max_speed] x [a, b], theta' = (u_s / L) tan u_psi."""
    def __init__(self, a: float, b: float, wheelbase: float = 1.0, max_speed: float = 1.0) -> None:
        """a in (-pi/2, 0), b in (0, pi/2): the steering limits to the right and to the left."""
    @property
    def min_left_radius(self) -> float:
        """L / tan(b)."""
    @property
    def min_right_radius(self) -> float:
        """L / tan(|a|)."""

class Airplane(_System):
    """The Dubins airplane (13.20) with theta' = u_omega: state (x, y, z, theta), action (u_z, u_omega)."""
    def __init__(self, max_climb_rate: float = 1.0, max_yaw_rate: float = 1.0, speed: float = 1.0) -> None: ...

class PlateBall(_System):
    """A ball rolling without slipping or spinning (13.21): state (theta, phi, x, y, psi), action (u1, u2).

    theta is a real latitude; f is singular at cos(theta) = 0."""
    def __init__(self, radius: float = 1.0, max_rate: float = 1.0) -> None: ...

class CircleTrapped(_System):
    """x' = y u, y' = -x u (13.22): trajectories stay on their circle about the origin."""
    def __init__(self, max_rate: float = 1.0) -> None: ...

# --- Section 13.2: phase spaces ------------------------------------------------------------------

class LinearSystem(_System):
    """x' = A x + B u (13.37), |u_i| <= u_max; the "exact" integrator applies."""
    def __init__(self, A: npt.ArrayLike, B: npt.ArrayLike, u_max: float = ...) -> None:
        """A: n x n, B: n x m (m >= 1), both finite; u_max may be infinite (the default)."""
    @property
    def A(self) -> np.ndarray:
        """The matrix A of x' = Ax + Bu."""
    @property
    def B(self) -> np.ndarray:
        """The matrix B of x' = Ax + Bu."""

class NonholonomicIntegrator(_System):
    """Brockett's system (13.43): x1' = u1, x2' = u2, x3' = x1 u2 - x2 u1."""
    def __init__(self, max_rate: float = 1.0) -> None: ...

class BetterUnicycle(_System):
    """The unicycle with an integrator on its speed (13.45): state (x, y, theta, s), action (u_a, u_omega)."""
    def __init__(self, max_speed: float = 1.0, max_acceleration: float = 1.0, max_turn_rate: float = 1.0) -> None: ...

class SecondOrderUnicycle(_System):
    """The second-order unicycle (13.46): state (x, y, theta, s, omega), action (u_a, u_alpha)."""
    def __init__(
        self,
        max_speed: float = 1.0,
        max_turn_rate: float = 1.0,
        max_acceleration: float = 1.0,
        max_angular_acceleration: float = 1.0,
    ) -> None: ...

class ContinuousSteeringCar(_System):
    """The continuous-steering car (13.47) at s = 1: state (x, y, theta, phi), the one action u_omega."""
    def __init__(self, wheelbase: float = 1.0, max_steer: float = 0.6, max_steer_rate: float = 1.0) -> None: ...

class SecondOrderCar(_System):
    """The simple car (13.15) with integrators on speed and steering: state (x, y, theta, s, phi),
    action (u_a, u_omega)."""
    def __init__(
        self,
        wheelbase: float = 1.0,
        max_steer: float = 0.6,
        max_speed: float = 1.0,
        max_acceleration: float = 1.0,
        max_steer_rate: float = 1.0,
    ) -> None: ...

class SmoothSteeringCar(_System):
    """The car with C^1 steering (13.48) at s = 1: state (x, y, theta, phi, omega), action u_alpha."""
    def __init__(
        self,
        wheelbase: float = 1.0,
        max_steer: float = 0.6,
        max_steer_rate: float = 1.0,
        max_steer_acceleration: float = 1.0,
    ) -> None: ...

class SmoothDifferentialDrive(_System):
    """The second-order differential drive (13.49): state (x, y, theta, omega_l, omega_r), action (u_l, u_r)."""
    def __init__(
        self,
        wheel_radius: float = 1.0,
        axle_length: float = 1.0,
        max_wheel_speed: float = 1.0,
        max_wheel_acceleration: float = 1.0,
    ) -> None: ...

class _Lagrangian(_System):
    def mass_matrix(self, q: _Vector) -> np.ndarray:
        """The mass matrix M(q) of the kinetic energy q'^T M(q) q' / 2 (13.126)."""
    def coriolis(self, q: _Vector, qdot: _Vector) -> np.ndarray:
        """The Coriolis matrix C(q, q') of (13.142) from the Christoffel symbols (13.147)."""
    def gravity(self, q: _Vector) -> np.ndarray:
        """The gravity term g(q) = dV/dq of (13.142)."""
    def energy(self, x: _Vector) -> float:
        """Total mechanical energy K + V, conserved when u = 0."""

class _Arm(_Lagrangian):
    def mass_matrix_derivative(self, q: _Vector, coordinate: int) -> np.ndarray:
        """dM/dq_i (0-based i), in closed form."""
    def kinetic_energy(self, x: _Vector) -> float:
        """Kinetic energy q'^T M(q) q' / 2."""
    def potential_energy(self, x: _Vector) -> float:
        """Potential energy V(q), gravity along -y."""

class TwoLinkArm(_Arm):
    """The two-link manipulator of Example 13.13 (corrected): state (theta1, theta2, theta1_dot,
    theta2_dot), action the joint torques (u1, u2); theta2 relative, gravity along -y."""
    def __init__(
        self,
        d1: float = 1.0,
        l1: float = 0.5,
        l2: float = 0.5,
        m1: float = 1.0,
        m2: float = 1.0,
        I1: float = 0.1,
        I2: float = 0.1,
        gravity: float = 9.81,
        max_torque: float = ...,
    ) -> None: ...

class PlanarArm(_Arm):
    """A planar open chain of n <= 8 revolute links (relative joint angles): state
    (theta1..thetan, theta1_dot..thetan_dot), action the n joint torques."""
    def __init__(
        self,
        link_lengths: Sequence[float],
        com_distances: Sequence[float],
        masses: Sequence[float],
        inertias: Sequence[float],
        gravity: float = 9.81,
        max_torque: float = ...,
    ) -> None: ...
    @property
    def links(self) -> int:
        """Number n of links."""
    def center_of_mass(self, q: _Vector, link: int) -> np.ndarray:
        """Centre of mass of link `link` (0-based) in the plane."""
    def com_jacobian(self, q: _Vector, link: int) -> np.ndarray:
        """The 2 x n Jacobian of the centre of mass of link `link` (0-based)."""

class SphereParticle(_Lagrangian):
    """A particle on the unit sphere (Example 13.14) via the constrained Lagrangian
    (13.179)-(13.180), corrected: state (q1, q2, q3, q1_dot, q2_dot, q3_dot), action a force in R^3."""
    def __init__(self, mass: float = 2.0, gravity: float = 0.0, max_force: float = ...) -> None: ...
    def multiplier(self, x: _Vector, u: _Vector) -> float:
        """The Lagrange multiplier lambda of (13.180), corrected."""
    def constraint_jacobian(self, q: _Vector) -> np.ndarray:
        """G(q) = 2 q^T, the Pfaffian form (13.176) of the sphere constraint."""

class IntegratedSystem(_System):
    """A system with integrators in front of some of its actions (Section 13.2.4); see add_integrators."""
    @property
    def integrated_actions(self) -> List[int]:
        """Indices of the inner actions that became states, in state order."""

def add_integrators(
    system: _System,
    actions: Union[str, int, Sequence[Union[str, int]]],
    max_rates: Union[float, Sequence[float]] = 1.0,
    state_names: Optional[Union[str, Sequence[str]]] = None,
    action_names: Optional[Union[str, Sequence[str]]] = None,
) -> IntegratedSystem:
    """Place an integrator in front of each chosen action of `system` (Section 13.2.4).

    Each chosen u_i becomes a state (appended in the order given) and its derivative takes its place
    as the action; |u_i'| <= max_rate. Default names follow the book: u_s -> (s, u_a),
    u_omega -> (omega, u_alpha), u_phi -> (phi, u_omega), u_l -> (omega_l, u_l),
    u_r -> (omega_r, u_r), otherwise u_X -> (X, u_X_dot). The result may be passed again to chain
    integrators. Raises ValueError for unknown names, bad indices, repeats or bad rates.
    """
