"""The main job on its built-in default (``scripts/demo``, or ``python -m kinoplan.demo``).

Plans the built-in bug trap (Dubins car) and parallel-parking (Reeds-Shepp car) scenarios with the
RDT of Figure 14.19 and the bidirectional RDT (``kp.plan``), re-simulates every plan from its start
and checks it with the scenario's validity checker, and draws the trees and paths
(kinoplan-demo.png). Then it simulates a unicycle (13.18) and a pendulum (13.65) with every integrator, prints each one's
error against the exact solution (unicycle arcs) or a tight-tolerance CVODE reference
(pendulum); computes the Dubins, Reeds-Shepp and Balkcom-Mason optimal paths between the same
pairs of configurations (Implementation 16 of Chapter 15), checks that simulating each path's
controls reaches its goal, and writes a picture of all of it (kinoplan-demo-simulator.png). Then it takes the built-in
parallel-parking scenarios, joins start and goal by the shortest Reeds-Shepp path, and lets the
scenario's validity checker decide whether that path is collision-free (it is not: the analytic
curve ignores the parked cars, which is why the planners are needed), drawn in
kinoplan-demo-scenario.png.
"""

from __future__ import annotations

import argparse
import math
import sys
from typing import Dict, List, Optional, Tuple

import numpy as np

import kinoplan as kp

UNICYCLE_CONTROLS = [([1.0, 0.6], 3.0), ([1.0, -0.9], 2.5), ([-0.5, 0.4], 2.0)]
PENDULUM_CONTROLS = [([0.0], 4.0), ([3.0], 2.0), ([0.0], 4.0)]
INTEGRATORS = ("euler", "rk4", "rk45", "cvode")
# Start at the origin; goals for the curve families (x, y, theta): a U-turn, a sideways shift
# (parallel parking) and a goal behind the car.
CURVE_GOALS = [(-1.0, 3.0, math.pi), (0.0, 1.2, 0.0), (-2.5, -1.0, 0.5)]
CURVE_RADIUS = 1.0


def unicycle_exact(x0: np.ndarray, controls, times: np.ndarray) -> np.ndarray:
    """Closed-form unicycle motion: straight lines and circular arcs of radius u_s / u_omega."""
    out = np.empty((len(times), 3))
    start, state = 0.0, np.array(x0, dtype=float)
    for u, duration in controls:
        us, w = u
        mask = (times >= start - 1e-12) & (times <= start + duration + 1e-12)
        tau = times[mask] - start
        th = state[2] + w * tau
        if abs(w) > 1e-12:
            out[mask, 0] = state[0] + us / w * (np.sin(th) - math.sin(state[2]))
            out[mask, 1] = state[1] - us / w * (np.cos(th) - math.cos(state[2]))
        else:
            out[mask, 0] = state[0] + us * tau * math.cos(state[2])
            out[mask, 1] = state[1] + us * tau * math.sin(state[2])
        out[mask, 2] = th
        th_end = state[2] + w * duration
        if abs(w) > 1e-12:
            state = np.array([state[0] + us / w * (math.sin(th_end) - math.sin(state[2])),
                              state[1] - us / w * (math.cos(th_end) - math.cos(state[2])), th_end])
        else:
            state = state + np.array([us * duration * math.cos(state[2]), us * duration * math.sin(state[2]), 0])
        start += duration
    return out


def wrapped_error(a: np.ndarray, b: np.ndarray, angle_mask: List[bool]) -> np.ndarray:
    diff = a - b
    for i, is_angle in enumerate(angle_mask):
        if is_angle:
            diff[:, i] = (diff[:, i] + math.pi) % (2 * math.pi) - math.pi
    return np.linalg.norm(diff, axis=1)


def run(out: str, step: float) -> Dict[str, Dict[str, float]]:
    car = kp.systems.Unicycle()
    pend = kp.systems.Pendulum(length=1.0, mass=1.0, gravity=9.81, drag=0.2)
    car_x0, pend_x0 = np.array([0.0, 0.0, 0.0]), np.array([2.0, 0.0])
    results: Dict[str, Dict[str, float]] = {"unicycle": {}, "pendulum": {}}
    car_runs, pend_runs = {}, {}
    reference = kp.simulate(pend, pend_x0, PENDULUM_CONTROLS, integrator="cvode", step=step, rtol=1e-12, atol=1e-14)
    for name in INTEGRATORS:
        traj = kp.simulate(car, car_x0, UNICYCLE_CONTROLS, integrator=name, step=step)
        err = wrapped_error(traj.x, unicycle_exact(car_x0, UNICYCLE_CONTROLS, traj.t), car.angle_mask)
        car_runs[name], results["unicycle"][name] = (traj, err), float(err.max())
        traj = kp.simulate(pend, pend_x0, PENDULUM_CONTROLS, integrator=name, step=step)
        err = wrapped_error(traj.x, reference.x, pend.angle_mask)
        pend_runs[name], results["pendulum"][name] = (traj, err), float(err.max())

    print(f"kinoplan {kp.__version__} demo: simulator, step {step}")
    print(f"{'integrator':<12}{'unicycle max error':>22}{'pendulum max error':>22}")
    for name in INTEGRATORS:
        print(f"{name:<12}{results['unicycle'][name]:>22.3e}{results['pendulum'][name]:>22.3e}")
    print("(unicycle against its closed-form arcs; pendulum against CVODE at rtol 1e-12)")

    curve_paths = curves_table()

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(13, 13))
    grid = fig.add_gridspec(3, 6)
    axes = np.array([[fig.add_subplot(grid[r, 0:3]), fig.add_subplot(grid[r, 3:6])] for r in range(2)])
    exact = unicycle_exact(car_x0, UNICYCLE_CONTROLS, car_runs["rk4"][0].t)
    ax = axes[0, 0]
    ax.plot(exact[:, 0], exact[:, 1], "k-", lw=3, alpha=0.3, label="exact arcs")
    for name in INTEGRATORS:
        ax.plot(car_runs[name][0].x[:, 0], car_runs[name][0].x[:, 1], lw=1, label=name)
    ax.set(title="Unicycle (13.18): path in the plane", xlabel="x", ylabel="y", aspect="equal")
    ax.legend()
    ax = axes[0, 1]
    for name in INTEGRATORS:
        ax.semilogy(car_runs[name][0].t, np.maximum(car_runs[name][1], 1e-17), label=name)
    ax.set(title="Unicycle: error against the closed form", xlabel="t [s]", ylabel="|x - x_exact|")
    ax.legend()
    ax = axes[1, 0]
    for name in INTEGRATORS:
        traj = pend_runs[name][0]
        ax.plot(traj.x[:, 0], traj.x[:, 1], ".", ms=1.5, label=name)
    ax.set(title="Pendulum (13.65), drag 0.2, thrust pulse: phase portrait", xlabel="theta (wrapped)",
           ylabel="theta_dot")
    ax.legend(markerscale=6)
    ax = axes[1, 1]
    for name in INTEGRATORS:
        ax.semilogy(pend_runs[name][0].t, np.maximum(pend_runs[name][1], 1e-17), label=name)
    ax.set(title="Pendulum: error against CVODE (rtol 1e-12)", xlabel="t [s]", ylabel="|x - x_ref|")
    ax.legend()
    for k, (goal, paths) in enumerate(curve_paths):
        ax = fig.add_subplot(grid[2, 2 * k : 2 * k + 2])
        for path in paths:
            kp.plot.curve(path, ax=ax, outlines=5)
        ax.set(title=f"optimal paths to ({goal[0]:g}, {goal[1]:g}, {goal[2]:.2f})", xlabel="x", ylabel="y")
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    print(f"wrote {out}")
    return results


def curves_table() -> List[Tuple[Tuple[float, float, float], List["kp.curves.CurvePath"]]]:
    """Dubins, Reeds-Shepp (radius 1) and Balkcom-Mason (r = L = 1) paths from the origin to each
    of CURVE_GOALS; prints word, length, duration and the endpoint error of simulating the path's
    controls with the matching system."""
    start = np.zeros(3)
    print(f"\noptimal curves from (0, 0, 0), turning radius {CURVE_RADIUS:g}, drive r = L = 1")
    print(f"{'goal':<22}{'family':<15}{'word':<14}{'length':>9}{'duration':>10}{'simulated error':>17}")
    out = []
    for goal in CURVE_GOALS:
        paths = [
            kp.curves.dubins(start, goal, CURVE_RADIUS),
            kp.curves.reeds_shepp(start, goal, CURVE_RADIUS),
            kp.curves.balkcom_mason(start, goal, wheel_radius=1.0, axle_length=1.0),
        ]
        for path in paths:
            final = kp.simulate(path.system, path.start, path.controls, integrator="rk4", step=1e-3).final_state
            error = np.abs(final - np.asarray(goal))
            error[2] = abs(math.remainder(error[2], 2 * math.pi))
            label = f"({goal[0]:g}, {goal[1]:g}, {goal[2]:.2f})"
            print(f"{label:<22}{path.family:<15}{path.word:<14}{path.length:>9.4f}{path.duration:>10.4f}"
                  f"{error.max():>17.2e}")
        out.append((goal, paths))
    return out


def scenario_check(out: str) -> None:
    """The shortest Reeds-Shepp path from start to goal of two parking scenarios, simulated and
    checked by the scenario's ValidityChecker (segments by clearance-certified bisection)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    print("\nscenario check: the shortest Reeds-Shepp path, start to goal, checked for collisions")
    fig, axes = plt.subplots(2, 1, figsize=(12, 7))
    for ax, clearance in zip(axes, (3.0, 1.2)):
        scenario = kp.scenarios.get("parallel_parking", clearance=clearance)
        car = scenario.system
        radius = 2.6 / math.tan(0.6)  # wheelbase / tan(max_steer) of the scenario's car
        path = kp.curves.reeds_shepp(scenario.start, scenario.goal.center, radius)
        trajectory = kp.simulate(path.system, path.start, path.controls, integrator="rk4", step=0.01)
        verdict = scenario.checker().trajectory_valid(trajectory)
        reached = scenario.goal.contains(trajectory.final_state)
        state = "collision-free" if verdict else f"collides at t = {verdict.first_invalid_time:.2f}"
        print(f"  {scenario.name} (clearance {clearance:g}, {type(car).__name__}): {path.word}, length "
              f"{path.length:.2f}, reaches the goal: {reached}, {state}")
        kp.plot.scenario(scenario, ax=ax, title=f"{scenario.name}, clearance {clearance:g}: {path.word}, {state}")
        ax.plot(trajectory.x[:, 0], trajectory.x[:, 1], "k-", lw=1)
    fig.tight_layout()
    fig.savefig(out, dpi=100)
    plt.close(fig)
    print(f"wrote {out}")


# The planning job: (scenario, planner, seed) planned by kp.plan and verified here.
PLANNING_JOBS = [("bug_trap", "rrt", 1), ("parallel_parking", "rrt", 1), ("parallel_parking", "birrt", 1)]


def plan_demo(out: str, time_limit: float = 30.0) -> List["kp.PlanResult"]:
    """Plans the built-in bug trap (Dubins car) and parallel-parking (Reeds-Shepp car) scenarios
    with the RDT of Figure 14.19 and the bidirectional RDT; re-simulates each plan here from the
    start with kp.simulate and lets the scenario's checker judge it; draws tree and path."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    print("planning (Chapter 14): each plan re-simulated from the start and checked here")
    print(f"{'scenario':<20}{'planner':<9}{'solved':>7}{'cost [s]':>10}{'time [s]':>10}{'iterations':>12}"
          f"{'nodes':>8}  re-simulated")
    fig, axes = plt.subplots(1, len(PLANNING_JOBS), figsize=(6 * len(PLANNING_JOBS), 6))
    results = []
    for ax, (name, planner, seed) in zip(axes, PLANNING_JOBS):
        scenario = kp.scenarios.get(name)
        result = kp.plan(scenario, planner=planner, time_limit=time_limit, seed=seed)
        trajectory = kp.simulate(scenario.system, scenario.start, result.controls, integrator="rk4", step=0.05)
        valid = bool(scenario.checker().trajectory_valid(trajectory))
        reached = scenario.goal.contains(trajectory.final_state)
        check = "valid, in the goal" if valid and reached else f"valid={valid}, in goal={reached}"
        print(f"{name:<20}{planner:<9}{str(result.exact):>7}{result.cost:>10.2f}{result.time:>10.3f}"
              f"{result.stats['iterations']:>12}{result.stats['nodes']:>8}  {check}")
        kp.plot.plan(result, scenario, ax=ax, title=f"{name}: {planner}, {result.time:.2f} s, cost {result.cost:.1f}")
        results.append(result)
    fig.tight_layout()
    fig.savefig(out, dpi=90)
    plt.close(fig)
    print(f"wrote {out}")
    return results


def main(argv: Optional[List[str]] = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", default="kinoplan-demo.png", help="picture to write (PNG)")
    parser.add_argument("--step", type=float, default=0.01, help="internal integration step")
    args = parser.parse_args(argv)
    root, dot, ext = args.out.rpartition(".")
    named = lambda suffix: f"{root}-{suffix}.{ext}" if dot else f"{args.out}-{suffix}.png"  # noqa: E731
    plans = plan_demo(args.out)
    print()
    run(named("simulator"), args.step)
    scenario_check(named("scenario"))
    return 0 if all(p.exact for p in plans) else 1


if __name__ == "__main__":
    sys.exit(main())
