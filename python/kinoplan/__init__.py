"""kinoplan: motion planning under differential constraints (LaValle, *Planning Algorithms*, Part IV).

Quick start::

    import kinoplan as kp
    car = kp.systems.Unicycle()
    traj = kp.simulate(car, [0, 0, 0], [([1.0, 0.5], 2.0)], integrator="rk4", step=0.01)
    traj.t, traj.x, traj.u, traj.final_state

    scenario = kp.scenarios.get("bug_trap")        # a built-in planning problem
    checker = scenario.checker()                   # X_free: collision and phase constraints
    checker.is_valid(scenario.start), kp.plot.scenario(scenario)

    result = kp.plan(scenario, planner="rrt", time_limit=2.0, seed=1)   # Chapter 14
    result.exact, result.cost, result.trajectory.x, kp.plot.plan(result, scenario)
"""

from . import curves, games, plot, systems
from ._core import (
    Goal,
    Robot,
    Scenario,
    ScenarioError,
    TrajectoryValidity,
    ValidityChecker,
    World2D,
    World3D,
    __version__,
)
from ._simulate import INTEGRATORS, Trajectory, simulate
from . import scenarios  # after Scenario: scenarios.get builds Scenario objects
from .planning import OPTIONS, PLANNERS, PlanResult, PlanTree, plan
from . import lattice
from . import feedback

__all__ = ["__version__", "systems", "games", "curves", "plot", "scenarios", "simulate", "Trajectory", "INTEGRATORS",
           "World2D", "World3D", "Robot", "Goal", "ValidityChecker", "TrajectoryValidity", "Scenario", "ScenarioError",
           "plan", "PlanResult", "PlanTree", "PLANNERS", "OPTIONS", "lattice", "feedback"]
