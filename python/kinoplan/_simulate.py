"""The system simulator (Section 14.3.2) for Python: numpy in, numpy out."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Iterable, Sequence, Tuple, Union

import numpy as np

#: Names accepted by ``simulate(..., integrator=...)``.
INTEGRATORS = ("euler", "rk4", "rk45", "cvode", "exact")

ArrayLike = Union[Sequence[float], np.ndarray, float]


@dataclass(frozen=True)
class Trajectory:
    """Samples of a simulated state trajectory.

    Attributes:
        t: sample times, shape (N,); increasing, or 0, -dt, ... for reverse-time simulation.
        x: states, shape (N, n); angles wrapped to (-pi, pi].
        u: the action in force from each sample on, shape (N, m).
        state_names: names of the state coordinates.
    """

    t: np.ndarray
    x: np.ndarray
    u: np.ndarray
    state_names: Tuple[str, ...] = ()

    @property
    def final_state(self) -> np.ndarray:
        """The last state, shape (n,)."""
        return self.x[-1].copy()

    def __len__(self) -> int:
        return int(self.t.shape[0])


def _controls_to_arrays(controls: Any, action_dim: int) -> Tuple[np.ndarray, np.ndarray]:
    if isinstance(controls, (str, bytes)) or not isinstance(controls, Iterable):
        raise TypeError("simulate: controls must be a list of (u, duration) pairs")
    actions, durations = [], []
    for k, pair in enumerate(controls):
        if isinstance(pair, (str, bytes)) or not isinstance(pair, Iterable):
            raise TypeError(f"simulate: controls[{k}] must be a (u, duration) pair")
        items = list(pair)
        if len(items) != 2:
            raise TypeError(f"simulate: controls[{k}] must be a (u, duration) pair, got {len(items)} items")
        u, duration = items
        try:
            u_array = np.asarray(u, dtype=float).reshape(-1)
        except (TypeError, ValueError) as error:
            raise TypeError(f"simulate: controls[{k}].u must be numbers: {error}") from None
        if u_array.shape[0] != action_dim:
            raise ValueError(
                f"simulate: controls[{k}].u has dimension {u_array.shape[0]}, expected {action_dim}"
            )
        if isinstance(duration, bool) or not isinstance(duration, (int, float, np.integer, np.floating)):
            raise TypeError(f"simulate: controls[{k}].duration must be a number")
        actions.append(u_array)
        durations.append(float(duration))
    u_matrix = np.array(actions, dtype=float).reshape(len(actions), action_dim)
    return u_matrix, np.array(durations, dtype=float)


def _number(value: Any, name: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise TypeError(f"simulate: {name} must be a number, got {type(value).__name__}")
    return float(value)


def simulate(
    system: Any,
    x0: ArrayLike,
    controls: Iterable[Tuple[ArrayLike, float]],
    integrator: str = "rk4",
    step: float = 0.01,
    reverse: bool = False,
    rtol: float = 1e-8,
    atol: float = 1e-10,
) -> Trajectory:
    """Simulate ``system`` from ``x0`` under a piecewise-constant action trajectory (14.1).

    Args:
        system: any system of :mod:`kinoplan.systems`.
        x0: initial state, shape (n,).
        controls: list of ``(u, duration)`` pairs applied one after the other; each duration > 0.
        integrator: ``"euler"`` (14.16), ``"rk4"`` (14.18), ``"rk45"`` (adaptive Dormand-Prince),
            ``"cvode"`` (SUNDIALS BDF) or ``"exact"`` (matrix exponential; linear systems only).
        step: internal step; each segment of duration d is split into ceil(d / step) equal
            substeps and the state is recorded after each.
        reverse: integrate backward in time (14.20): segment k covers the k-th interval going
            back from time 0, the times are 0, -dt, ...; simulating forward from the final state
            with the controls in reverse order returns to ``x0``.
        rtol, atol: tolerances of ``"rk45"`` and ``"cvode"``.

    Returns:
        A :class:`Trajectory` with ``t`` (N,), ``x`` (N, n), ``u`` (N, m) and ``final_state``.

    Raises:
        ValueError: wrong dimensions, NaN or infinite values, non-positive step or duration,
            an action outside the system's action set, an unknown integrator name.
        TypeError: arguments of the wrong type.
    """
    if not hasattr(system, "_simulate"):
        raise TypeError(f"simulate: system must be a kinoplan system, got {type(system).__name__}")
    if not isinstance(integrator, str):
        raise TypeError("simulate: integrator must be a string")
    try:
        x0_array = np.asarray(x0, dtype=float).reshape(-1)
    except (TypeError, ValueError) as error:
        raise TypeError(f"simulate: x0 must be numbers: {error}") from None
    step_value = _number(step, "step")
    rtol_value, atol_value = _number(rtol, "rtol"), _number(atol, "atol")
    u_matrix, durations = _controls_to_arrays(controls, system.action_dim)
    t, x, u = system._simulate(
        x0_array, u_matrix, durations, integrator, step_value, bool(reverse), rtol_value, atol_value
    )
    return Trajectory(
        t=np.asarray(t), x=np.asarray(x), u=np.asarray(u), state_names=tuple(system.state_names)
    )
