"""The differential models of Chapter 13 (x' = f(x, u)).

Every system has ``state_dim``, ``action_dim``, ``state_names``, ``action_names``,
``action_lower``, ``action_upper``, ``angle_mask`` and ``f(x, u)``, and works with
:func:`kinoplan.simulate`.
"""

from ._core import systems as _compiled

# One name per line: the families are bound in separate files and added here one by one.
DifferentialDrive = _compiled.DifferentialDrive
Integrators = _compiled.Integrators
Pendulum = _compiled.Pendulum
SimpleCar = _compiled.SimpleCar
TrailerCar = _compiled.TrailerCar
Unicycle = _compiled.Unicycle

__all__ = [
    "DifferentialDrive",
    "Integrators",
    "Pendulum",
    "SimpleCar",
    "TrailerCar",
    "Unicycle",
]
