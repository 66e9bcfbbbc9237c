"""kp.plan: every planner's plan is re-simulated here with kp.simulate and re-checked with the
scenario's own checker, independently of the planner; bad input raises ValueError/TypeError."""

import math

import numpy as np
import pytest

import kinoplan as kp

STEP = 0.05  # the planners' default integration step h

# A scenario each planner solves quickly at a fixed seed (the steering planners need a system with
# an exact BVP solver: the Dubins car of the bug trap).
CASES = {
    "rrt": "bug_trap",
    "rrt-random": "empty",
    "birrt": "forest",
    "rrt-rc": "bug_trap",
    "sst": "empty",
    "est": "empty",
    "potential": "empty",
    "rrt-steer": "bug_trap",
    "prm-steer": "bug_trap",
    "rrt*-steer": "bug_trap",
    "lattice": "point_mass_polygons",
    "cell": "bug_trap",
    "cell-backward": "bug_trap",
    "cell-bidirectional": "bug_trap",
    "lattice-primitives": "bug_trap",
    "maneuver-automaton": "second_order_car",
}


def independent_check(scenario, result):
    """The plan's controls simulated here from x_I: valid and ending in X_G."""
    assert result.solved and result.exact
    system = scenario.system
    for u, duration in result.controls:
        assert duration > 0 and np.all(np.isfinite(u))
    trajectory = kp.simulate(system, scenario.start, result.controls, integrator="rk4", step=STEP)
    assert scenario.checker().trajectory_valid(trajectory)
    assert scenario.goal.contains(trajectory.final_state)
    assert trajectory.final_state == pytest.approx(result.trajectory.final_state, abs=1e-9)
    assert result.cost == pytest.approx(sum(d for _, d in result.controls), rel=1e-12)
    assert result.trajectory.x.shape[1] == len(scenario.start)
    assert result.trajectory.state_names == tuple(system.state_names)


@pytest.mark.parametrize("planner", kp.PLANNERS)
def test_every_planner_solves_its_scenario_and_the_plan_checks_out(planner):
    assert planner in CASES, f"no test scenario for planner {planner}"
    scenario = kp.scenarios.get(CASES[planner])
    options = {"stop_at_first_solution": True} if planner in ("sst", "rrt*-steer") else {}
    if planner == "est":
        options["primitive_duration"] = 2.0  # EST's random controls need long primitives to spread
    result = kp.plan(scenario, planner=planner, time_limit=30.0, seed=3, **options)
    independent_check(scenario, result)
    assert result.planner == planner
    assert bool(result)
    assert result.stats["iterations"] > 0 and result.time > 0
    assert result.solutions.shape[1] == 2 and result.solutions[-1, 1] == pytest.approx(result.cost)
    # Improving solutions only (anytime planners): costs non-increasing in time.
    assert np.all(np.diff(result.solutions[:, 1]) <= 1e-12)
    assert np.all(np.diff(result.solutions[:, 0]) >= 0)


def test_the_triple_integrator_and_speed_adaptive_lattices_plan_from_python():
    # Exercise 2: the triple integrator's lattice (Delta t = 1) among the polygons; a plan of
    # whole steps of Delta t from rest, ending with the three-piece connection into X_G.
    jerk = kp.scenarios.get("point_mass_jerk")
    result = kp.plan(jerk, "lattice", primitive_duration=1.0, max_refinements=0)
    independent_check(jerk, result)
    # No faster than the speed bound allows: at least 16.5 m along each axis at |q'| <= 2.
    assert result.cost >= 16.5 / 2.0
    # Implementation 10 on the point mass: the lattice edges (all but the two pieces of the goal
    # connection) last whole numbers of Delta t / M = 0.25, some of them less than Delta t.
    polygons = kp.scenarios.get("point_mass_polygons")
    adaptive = kp.plan(polygons, "lattice", primitive_duration=1.0, step=0.125, lattice_subdivisions=4)
    independent_check(polygons, adaptive)
    quarters = [d / 0.25 for _, d in adaptive.controls][:-2]
    assert all(abs(q - round(q)) < 1e-9 for q in quarters)
    assert any(abs(q / 4 - round(q / 4)) > 1e-9 for q in quarters)
    with pytest.raises(ValueError, match="lattice_subdivisions must lie in \\[1, 64\\], got 0"):
        kp.plan(polygons, "lattice", lattice_subdivisions=0)


def test_the_arm_plans_on_its_acceleration_lattice_from_python():
    # Figure 14.15: the two-link arm among its obstacles on the lattice of grid accelerations
    # (K = 2 levels, Delta t = 0.2). The torques lie within the limits, the plan checks out when
    # simulated here, and its duration is whole steps of Delta t (the goal connection included).
    arm = kp.scenarios.get("two_link_arm")
    result = kp.plan(arm, "lattice", primitive_duration=0.2, step=0.02, lattice_action_levels=2, max_refinements=0)
    independent_check(arm, result)
    assert max(np.max(np.abs(u)) for u, _ in result.controls) <= 30.0
    steps = result.cost / 0.2
    assert abs(steps - round(steps)) < 1e-9
    with pytest.raises(ValueError, match="lattice_action_levels must lie in \\[0, 64\\]"):
        kp.plan(arm, "lattice", lattice_action_levels=65)


def test_the_same_seed_gives_the_same_plan():
    scenario = kp.scenarios.get("forest")
    a = kp.plan(scenario, "rrt", time_limit=30.0, seed=11)
    b = kp.plan(scenario, "rrt", time_limit=30.0, seed=11)
    c = kp.plan(scenario, "rrt", time_limit=30.0, seed=12)
    assert len(a.controls) == len(b.controls)
    for (ua, da), (ub, db) in zip(a.controls, b.controls):
        assert np.array_equal(ua, ub) and da == db
    assert a.stats["iterations"] == b.stats["iterations"]
    assert a.stats["iterations"] != c.stats["iterations"] or len(a.controls) != len(c.controls)


def test_the_tree_is_consistent_with_its_edges():
    scenario = kp.scenarios.get("empty")
    result = kp.plan(scenario, "rrt", time_limit=30.0, seed=1, max_iterations=300, goal_bias=0.0)
    tree = result.tree
    n = len(tree)
    assert n == result.stats["nodes"] and tree.parents[0] == -1
    assert tree.states.shape == (n, 3) and tree.actions.shape == (n, 2) and tree.swath_begin.shape == (n + 1,)
    for v in range(1, n):
        assert 0 <= tree.parents[v] < n
        edge = tree.edge(v)
        # One state per integration step of the edge, both ends included; re-simulated here.
        steps = int(round(tree.durations[v] / STEP))
        assert edge.shape == (steps + 1, 3)
        again = kp.simulate(scenario.system, edge[0], [(tree.actions[v], tree.durations[v])], step=STEP)
        assert again.final_state == pytest.approx(tree.states[v], abs=1e-9)


def test_progress_reports_and_a_failing_callback_stops_the_planner():
    scenario = kp.scenarios.get("bug_trap")
    reports = []
    result = kp.plan(scenario, "rrt", time_limit=30.0, seed=1, progress=reports.append, progress_interval=1e-4)
    assert result.exact and reports and reports[-1]["finished"]
    assert all(not r["finished"] for r in reports[:-1])
    assert reports[-1]["best_cost"] == pytest.approx(result.cost)
    assert [r["iterations"] for r in reports] == sorted(r["iterations"] for r in reports)

    class Stop(Exception):
        pass

    def stop(report):
        if report["iterations"] > 10:
            raise Stop()

    unreachable = kp.Scenario(system=scenario.system, world=scenario.world, robot=scenario.robot,
                              start=scenario.start, goal={"center": [12.0, 9.0, 1.0], "radius": 1e-9},
                              bounds=scenario.bounds, name="tiny_goal")
    with pytest.raises(Stop):
        kp.plan(unreachable, "rrt", time_limit=60.0, seed=1, progress=stop, progress_interval=1e-4)


def test_an_unreachable_goal_returns_the_nearest_approximate_plan():
    scenario = kp.scenarios.get("empty")
    far = kp.Scenario(system=scenario.system, world=scenario.world, robot=scenario.robot, start=scenario.start,
                      goal={"center": [17.0, 17.0, 0.0], "radius": 1e-9}, bounds=scenario.bounds)
    result = kp.plan(far, "rrt", time_limit=30.0, seed=2, max_iterations=500)
    assert result.solved and not result.exact and not result
    assert result.message == "iteration limit"
    trajectory = kp.simulate(far.system, far.start, result.controls, step=STEP)
    assert far.checker().trajectory_valid(trajectory)
    assert far.goal.distance(trajectory.final_state) == pytest.approx(result.goal_distance, abs=1e-9)
    assert result.goal_distance < far.goal.distance(far.start)


def test_plot_plan_draws_tree_and_path(tmp_path):
    matplotlib = pytest.importorskip("matplotlib")
    matplotlib.use("Agg")
    scenario = kp.scenarios.get("bug_trap")
    result = kp.plan(scenario, "rrt", time_limit=30.0, seed=1)
    ax = kp.plot.plan(result, scenario)
    labels = [line.get_label() for line in ax.get_lines()]
    assert any(label.startswith("plan, cost") for label in labels)
    assert len(ax.collections) >= 1  # the tree
    ax.figure.savefig(tmp_path / "plan.png")
    assert (tmp_path / "plan.png").stat().st_size > 1000


def test_goal_steering_ends_at_the_goal_centre_with_a_reeds_shepp_path():
    """goal_steer = 1 without goal bias in the empty world: the first vertex's exact shot is free,
    so one iteration solves it, and the plan (one primitive, then the shortest Reeds-Shepp path of
    radius L / tan(phi_max)) ends at the centre of X_G."""
    scenario = kp.scenarios.get("empty")
    result = kp.plan(scenario, "rrt", seed=3, goal_bias=0.0, goal_steer=1.0)
    independent_check(scenario, result)
    assert result.stats["iterations"] == 1 and result.stats["goal_shots"] == 1
    vertex = result.tree.states[1]
    car = scenario.system
    radius = car.wheelbase / math.tan(car.max_steer)
    assert car.minimum_turning_radius == pytest.approx(radius, rel=1e-15)
    path = kp.curves.reeds_shepp(vertex, scenario.goal.center, radius=radius)
    assert result.cost == pytest.approx(0.5 + path.length / car.action_upper[0], rel=1e-12)
    assert result.trajectory.final_state == pytest.approx(scenario.goal.center, abs=1e-6)


def test_bad_input_raises_value_or_type_error():
    scenario = kp.scenarios.get("empty")
    with pytest.raises(ValueError, match="unknown planner 'rrt-magic'"):
        kp.plan(scenario, "rrt-magic")
    with pytest.raises(ValueError, match="unknown option 'speed'"):
        kp.plan(scenario, "rrt", speed=3)
    for bad in (0.0, -1.0, math.nan):
        with pytest.raises(ValueError, match="time_limit must be positive"):
            kp.plan(scenario, "rrt", time_limit=bad)
    with pytest.raises(ValueError, match="goal_bias"):
        kp.plan(scenario, "rrt", goal_bias=1.5)
    with pytest.raises(ValueError, match="goal_steer must lie in \\[0, 1\\]"):
        kp.plan(scenario, "rrt", goal_steer=-0.5)
    with pytest.raises(ValueError, match="multiple of step"):
        kp.plan(scenario, "rrt", primitive_duration=0.33, step=0.1)
    with pytest.raises(ValueError, match="max_iterations must be positive"):
        kp.plan(scenario, "rrt", max_iterations=0)
    with pytest.raises(TypeError, match="max_iterations must be an integer"):
        kp.plan(scenario, "rrt", max_iterations=2.5)
    with pytest.raises(TypeError, match="clip_at_sample must be a bool"):
        kp.plan(scenario, "rrt", clip_at_sample=1)
    with pytest.raises(TypeError, match="scenario must be a kinoplan.Scenario"):
        kp.plan("empty")
    with pytest.raises(TypeError, match="seed"):
        kp.plan(scenario, "rrt", seed=1.5)
    # A steering planner on a system without an exact steering function.
    with pytest.raises(ValueError, match="steering"):
        kp.plan(kp.scenarios.get("parallel_parking_trailer"), "prm-steer", time_limit=1.0)
    # The motion-primitive lattice: the simple car only, and headings a multiple of 4.
    with pytest.raises(ValueError, match="lattice-primitives: applies to the simple car"):
        kp.plan(kp.scenarios.get("point_mass_polygons"), "lattice-primitives", time_limit=1.0)
    with pytest.raises(ValueError, match="lattice_headings must be a multiple of 4"):
        kp.plan(scenario, "lattice-primitives", lattice_headings=30)
    with pytest.raises(ValueError, match="lattice_weight must be >= 1"):
        kp.plan(scenario, "lattice-primitives", lattice_weight=0.5)
    # Start in collision and goal outside the bounds are refused when the problem is made.
    with pytest.raises(ValueError, match="start"):
        kp.Scenario(system=scenario.system, world=kp.scenarios.get("bug_trap").world, robot=scenario.robot,
                    start=[10.0, 14.8, 0.0], goal=scenario.goal, bounds=scenario.bounds)
    with pytest.raises(ValueError, match="goal.center"):
        kp.Scenario(system=scenario.system, world=scenario.world, robot=scenario.robot, start=scenario.start,
                    goal={"center": [25.0, 5.0, 0.0], "radius": 0.5}, bounds=scenario.bounds)


def test_the_demo_plans_its_scenarios(tmp_path):
    pytest.importorskip("matplotlib")
    from kinoplan import demo

    out = tmp_path / "demo.png"
    results = demo.plan_demo(str(out))
    assert len(results) == len(demo.PLANNING_JOBS) and all(r.exact for r in results)
    assert out.stat().st_size > 1000


class PythonCar:
    """The simple car (13.15) written in Python: x' = u_s cos theta, y' = u_s sin theta,
    theta' = (u_s / L) tan u_phi."""

    state_dim, action_dim = 3, 2
    action_lower = np.array([-1.0, -0.6])
    action_upper = np.array([1.0, 0.6])
    angle_mask = [False, False, True]
    state_names = ("x", "y", "theta")

    def __init__(self):
        self.calls = 0

    def f(self, x, u):
        self.calls += 1
        return np.array([u[0] * math.cos(x[2]), u[0] * math.sin(x[2]), u[0] * math.tan(u[1])])


def test_a_python_defined_system_is_planned_correctly():
    scenario = kp.scenarios.get("empty")  # its SimpleCar: wheelbase 1, max_steer 0.6, speeds in [-1, 1]
    car = PythonCar()
    result = kp.plan(scenario, "rrt", time_limit=60.0, seed=1, system=car)
    assert result.exact and car.calls > 0
    assert result.trajectory.state_names == ("x", "y", "theta")
    # The same dynamics bound in C++ must agree with the plan: simulated with the built-in car
    # (no Python in the loop), the controls reach the goal without collision.
    trajectory = kp.simulate(scenario.system, scenario.start, result.controls, step=STEP)
    assert trajectory.final_state == pytest.approx(result.trajectory.final_state, abs=1e-9)
    assert scenario.checker().trajectory_valid(trajectory) and scenario.goal.contains(trajectory.final_state)
    for u, _ in result.controls:
        assert np.all(u >= car.action_lower) and np.all(u <= car.action_upper)


def test_a_bad_python_system_is_refused():
    scenario = kp.scenarios.get("empty")

    class Broken(PythonCar):
        def f(self, x, u):
            return np.zeros(2)

    with pytest.raises(ValueError, match="system.f returned 2 numbers, expected 3"):
        kp.plan(scenario, "rrt", time_limit=5.0, system=Broken())

    class Raising(PythonCar):
        def f(self, x, u):
            raise ZeroDivisionError("inside f")

    with pytest.raises(ZeroDivisionError, match="inside f"):
        kp.plan(scenario, "rrt", time_limit=5.0, system=Raising())
    with pytest.raises(TypeError, match="system must have f"):
        kp.plan(scenario, "rrt", system=object())

    class FourStates(PythonCar):
        state_dim = 4
        angle_mask = [False, False, True, False]

    with pytest.raises(ValueError, match="start"):
        kp.plan(scenario, "rrt", system=FourStates())
