"""The differential models of Chapter 13 (x' = f(x, u)).

Every system has ``state_dim``, ``action_dim``, ``state_names``, ``action_names``,
``action_lower``, ``action_upper``, ``angle_mask`` and ``f(x, u)``, and works with
:func:`kinoplan.simulate`.
"""

from ._core import systems as _compiled

Integrators = _compiled.Integrators
Pendulum = _compiled.Pendulum
Unicycle = _compiled.Unicycle

__all__ = ["Integrators", "Pendulum", "Unicycle"]
