"""The differential models of Chapter 13 (x' = f(x, u)).

Every system has ``state_dim``, ``action_dim``, ``state_names``, ``action_names``,
``action_lower``, ``action_upper``, ``angle_mask`` and ``f(x, u)``, and works with
:func:`kinoplan.simulate`.
"""

from ._core import systems as _compiled

# One name per line: the families are bound in separate files and added here one by one.
Airplane = _compiled.Airplane
BetterUnicycle = _compiled.BetterUnicycle
BoxPusher = _compiled.BoxPusher
CircleTrapped = _compiled.CircleTrapped
ContinuousSteeringCar = _compiled.ContinuousSteeringCar
DifferentialDrive = _compiled.DifferentialDrive
IntegratedSystem = _compiled.IntegratedSystem
Integrators = _compiled.Integrators
LinearSystem = _compiled.LinearSystem
LunarLander = _compiled.LunarLander
NonholonomicIntegrator = _compiled.NonholonomicIntegrator
Pendulum = _compiled.Pendulum
PlanarArm = _compiled.PlanarArm
PlanarRigidBody = _compiled.PlanarRigidBody
PlateBall = _compiled.PlateBall
RigidBody3D = _compiled.RigidBody3D
SecondOrderUnicycle = _compiled.SecondOrderUnicycle
SimpleCar = _compiled.SimpleCar
SkiddingCar = _compiled.SkiddingCar
SmoothDifferentialDrive = _compiled.SmoothDifferentialDrive
SmoothSteeringCar = _compiled.SmoothSteeringCar
SecondOrderCar = _compiled.SecondOrderCar
SphereParticle = _compiled.SphereParticle
TrailerCar = _compiled.TrailerCar
TwoLinkArm = _compiled.TwoLinkArm
Unicycle = _compiled.Unicycle
add_integrators = _compiled.add_integrators

__all__ = [
    "Airplane",
    "BetterUnicycle",
    "BoxPusher",
    "CircleTrapped",
    "ContinuousSteeringCar",
    "DifferentialDrive",
    "IntegratedSystem",
    "Integrators",
    "LinearSystem",
    "LunarLander",
    "NonholonomicIntegrator",
    "Pendulum",
    "PlanarArm",
    "PlanarRigidBody",
    "PlateBall",
    "RigidBody3D",
    "SecondOrderUnicycle",
    "SimpleCar",
    "SkiddingCar",
    "SmoothDifferentialDrive",
    "SmoothSteeringCar",
    "SecondOrderCar",
    "SphereParticle",
    "TrailerCar",
    "TwoLinkArm",
    "Unicycle",
    "add_integrators",
]
