"""Worlds, robots, goals, validity checkers and scenarios from Python (issue 5), checked against
geometry: analytic distances, contact times, the stopping-distance constraint of Example 14.1."""

import json
import math
from pathlib import Path

import numpy as np
import pytest

import kinoplan as kp

SCHEMA = Path(__file__).resolve().parents[2] / "data" / "scenarios" / "schema.json"


# ---- worlds and the checker ---------------------------------------------------------------------


def disc_world():
    world = kp.World2D()
    world.add_circle([5.0, 0.0], 1.0)
    return world


def test_clearance_of_discs_is_the_distance_of_centres_minus_the_radii():
    world = disc_world()
    checker = kp.ValidityChecker(world, kp.systems.Unicycle(), kp.Robot.circle(0.5))
    for x in (0.0, 1.0, 2.5, 3.4):
        assert checker.clearance([x, 0.0, 0.3]) == pytest.approx(5.0 - 1.0 - 0.5 - x, abs=1e-9)
    assert checker.is_valid([3.4, 0.0, 0.0])
    assert not checker.is_valid([3.6, 0.0, 0.0])
    assert checker.clearance([3.6, 0.0, 0.0]) == 0.0
    # An empty world is infinitely far.
    assert kp.ValidityChecker(kp.World2D(), kp.systems.Unicycle(), kp.Robot.circle(0.5)).clearance([0, 0, 0]) == math.inf


def test_box_robot_rotation_changes_contact_as_the_geometry_says():
    # A 2 x 0.4 box robot at (0, 0) and a wall x >= 0.9: along x it reaches 1.0 (contact), turned by
    # 90 degrees only 0.2 (free, clearance 0.7).
    world = kp.World2D()
    world.add_box([5.9, 0.0], [10.0, 10.0])
    checker = kp.ValidityChecker(world, kp.systems.Unicycle(), kp.Robot.box([2.0, 0.4]))
    assert not checker.is_valid([0.0, 0.0, 0.0])
    assert checker.is_valid([0.0, 0.0, math.pi / 2])
    assert checker.clearance([0.0, 0.0, math.pi / 2]) == pytest.approx(0.7, abs=1e-8)


def test_is_valid_many_matches_is_valid():
    world = disc_world()
    checker = kp.ValidityChecker(world, kp.systems.SimpleCar(), kp.Robot.circle(0.5))
    rng = np.random.default_rng(3)
    X = np.column_stack([rng.uniform(0, 10, 500), rng.uniform(-3, 3, 500), rng.uniform(-math.pi, math.pi, 500)])
    many = checker.is_valid_many(X)
    assert many.dtype == bool and many.shape == (500,)
    assert list(many) == [checker.is_valid(x) for x in X]
    # Against the analytic test: free iff |c - p| > 1.5.
    assert list(many) == [bool(np.hypot(x[0] - 5.0, x[1]) > 1.5) for x in X]


def test_thin_wall_missed_by_endpoints_is_caught_by_the_segment_check():
    world = kp.World2D()
    world.add_box([5.0, 0.0], [0.05, 4.0])  # a wall 0.05 thick
    checker = kp.ValidityChecker(world, kp.systems.Unicycle(), kp.Robot.circle(0.01), tolerance=0.01)
    a, b = [0.0, 0.0, 0.0], [10.0, 0.0, 0.0]
    assert checker.is_valid(a) and checker.is_valid(b)
    assert not checker.segment_valid(a, b)
    assert checker.segment_valid([0.0, 3.0, 0.0], [10.0, 3.0, 0.0])


def test_trajectory_first_invalid_time_is_the_contact_time():
    # The unicycle drives along x at speed 1 toward a disc of radius 1 at (5, 0); the robot disc of
    # radius 0.5 first touches it at x = 3.5, i.e. t = 3.5.
    world = disc_world()
    car = kp.systems.Unicycle()
    checker = kp.ValidityChecker(world, car, kp.Robot.circle(0.5), tolerance=1e-3)
    trajectory = kp.simulate(car, [0.0, 0.0, 0.0], [([1.0, 0.0], 5.0)], integrator="rk4", step=0.5)
    result = checker.trajectory_valid(trajectory)
    assert not result and not result.valid
    assert 3.5 <= result.first_invalid_time <= 3.5 + 2e-3
    free = kp.simulate(car, [0.0, 0.0, 0.0], [([1.0, 0.0], 3.0)], integrator="rk4", step=0.5)
    assert checker.trajectory_valid(free)
    assert math.isnan(checker.trajectory_valid(free).first_invalid_time)


def test_stopping_distance_phase_constraint_of_example_14_1():
    # Example 14.1: a double integrator q'' = u, |u| <= 1, moving toward a wall at q = 10 can stop
    # before it iff q + q'|q'| / 2 <= 10 (when moving toward it); h(x) = q + max(q', 0)^2 / 2 - 10.
    system = kp.systems.Integrators(order=2, dim=1, u_max=1.0)
    world = kp.World2D()
    with pytest.raises(ValueError, match="planar robot|configuration"):
        kp.ValidityChecker(world, system, kp.Robot.circle(0.1))  # a 1-D chain has no planar pose
    planar = kp.systems.Integrators(order=2, dim=2, u_max=1.0)

    def stopping(x):
        return x[0] + max(x[2], 0.0) ** 2 / 2.0 - 10.0

    checker = kp.ValidityChecker(world, planar, kp.Robot.circle(0.1), phase_constraints=[stopping])
    assert checker.is_valid([6.0, 0.0, 2.0, 0.0])       # stops at 8
    assert checker.is_valid([8.0, 0.0, 2.0, 0.0])       # stops exactly at 10
    assert not checker.is_valid([8.1, 0.0, 2.0, 0.0])   # would hit the wall
    assert checker.is_valid([9.9, 0.0, -3.0, 0.0])      # moving away
    assert not checker.satisfies_constraints([9.0, 0.0, 1.5, 0.0])


def test_velocity_bounds_are_phase_constraints():
    checker = kp.ValidityChecker(kp.World2D(), kp.systems.Integrators(order=2, dim=2), kp.Robot.circle(0.1),
                                 bounds=([-10, -10, -1, -1], [10, 10, 1, 1]))
    assert checker.is_valid([0, 0, 1.0, -1.0])
    assert not checker.is_valid([0, 0, 1.01, 0.0])


def test_world3d_sphere_clearance_and_mesh_from_arrays():
    world = kp.World3D()
    world.add_sphere([0.0, 0.0, 5.0], 1.0)
    body = kp.systems.RigidBody3D(mass=1.0, inertia=[1.0, 1.0, 1.0])
    checker = kp.ValidityChecker(world, body, kp.Robot.sphere(0.5))
    x = np.zeros(13)
    x[6] = 1.0
    assert checker.clearance(x) == pytest.approx(3.5, abs=1e-8)
    # A unit cube as a mesh (12 triangles) 2 above the body: clearance 2 - 0.5.
    v = np.array([[i, j, k] for i in (0, 1) for j in (0, 1) for k in (0, 1)], dtype=float) + [-0.5, -0.5, -3.0]
    t = np.array([[0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5], [0, 4, 5], [0, 5, 1],
                  [2, 3, 7], [2, 7, 6], [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3]])
    world.add_mesh(v, t)
    assert len(world) == 2
    assert checker.clearance(x) == pytest.approx(1.5, abs=1e-6)
    assert world.obstacles[1]["type"] == "mesh"


def test_world3d_mesh_from_an_obj_file_matches_the_box(tmp_path):
    # The cube [1, 2]^3 as an OBJ file, and the same cube as a box: the same clearance from a sphere.
    obj = tmp_path / "cube.obj"
    corners = [(x, y, z) for x in (1, 2) for y in (1, 2) for z in (1, 2)]
    faces = [(1, 2, 4, 3), (5, 7, 8, 6), (1, 5, 6, 2), (3, 4, 8, 7), (1, 3, 7, 5), (2, 6, 8, 4)]
    obj.write_text("".join(f"v {x} {y} {z}\n" for x, y, z in corners) + "".join(f"f {a} {b} {c} {d}\n" for a, b, c, d in faces))
    mesh_world, box_world = kp.World3D(), kp.World3D()
    mesh_world.add_mesh(obj)
    box_world.add_box([1.5, 1.5, 1.5], [1, 1, 1])
    body = kp.systems.RigidBody3D(mass=1.0, inertia=[1.0, 1.0, 1.0])
    x = np.zeros(13)
    x[6] = 1.0
    for p in ([-1.0, 1.5, 1.5], [4.0, 4.0, 0.0], [1.5, 1.5, 3.2]):
        x[:3] = p
        d_mesh = kp.ValidityChecker(mesh_world, body, kp.Robot.sphere(0.2)).clearance(x)
        d_box = kp.ValidityChecker(box_world, body, kp.Robot.sphere(0.2)).clearance(x)
        assert d_mesh == pytest.approx(d_box, abs=1e-9)
    with pytest.raises(ValueError, match="missing.obj"):
        kp.World3D().add_mesh(tmp_path / "missing.obj")


def test_robot_bodies_follow_the_trailer_kinematics():
    car = kp.systems.TrailerCar(hitch_lengths=[2.0, 1.5])
    robot = kp.Robot.default(car)
    assert robot.linkage == "trailer_chain" and len(robot.bodies) == 3
    q = np.array([1.0, 2.0, 0.3, -0.4, 0.9])
    poses = robot.poses(q)
    # p_i = p_{i-1} - d_i (cos theta_i, sin theta_i), heading theta_i (13.19).
    p1 = q[:2] - 2.0 * np.array([math.cos(q[3]), math.sin(q[3])])
    p2 = p1 - 1.5 * np.array([math.cos(q[4]), math.sin(q[4])])
    np.testing.assert_allclose(poses[1], [*p1, q[3]], atol=1e-12)
    np.testing.assert_allclose(poses[2], [*p2, q[4]], atol=1e-12)


def test_arm_links_follow_the_forward_kinematics():
    arm = kp.systems.TwoLinkArm(d1=1.0, l2=0.5)
    robot = kp.Robot.default(arm)
    poses = robot.poses([0.4, 0.7])
    np.testing.assert_allclose(poses[0], [0.0, 0.0, 0.4], atol=1e-12)
    np.testing.assert_allclose(poses[1], [math.cos(0.4), math.sin(0.4), 1.1], atol=1e-12)


def test_bad_inputs_raise_clear_errors():
    world = kp.World2D()
    with pytest.raises(ValueError, match="radius"):
        world.add_circle([0, 0], -1.0)
    with pytest.raises(ValueError, match="must be finite"):
        world.add_circle([0, math.nan], 1.0)
    with pytest.raises(ValueError, match="Polygon"):
        world.add_polygon([[0, 0], [1, 1], [1, 0], [0, 1]])  # self-intersecting
    with pytest.raises(ValueError, match="shape"):
        world.add_polygon([[0, 0, 0], [1, 0, 0], [0, 1, 0]])
    checker = kp.ValidityChecker(world, kp.systems.Unicycle(), kp.Robot.circle(0.5))
    with pytest.raises(ValueError, match="dimension"):
        checker.is_valid([0.0, 0.0])
    with pytest.raises(ValueError, match="finite"):
        checker.is_valid([0.0, math.inf, 0.0])
    with pytest.raises(ValueError, match="tolerance"):
        kp.ValidityChecker(world, kp.systems.Unicycle(), kp.Robot.circle(0.5), tolerance=-1.0)
    with pytest.raises(TypeError, match="system must be one of"):
        kp.ValidityChecker(world, kp.systems.Pendulum(), kp.Robot.circle(0.5))
    with pytest.raises(TypeError, match="callable"):
        kp.ValidityChecker(world, kp.systems.Unicycle(), kp.Robot.circle(0.5), phase_constraints=[3.0])
    with pytest.raises(ValueError, match="2 \\(planar\\) or 3"):
        kp.Robot.box([1.0])
    with pytest.raises(ValueError, match="rotation"):
        kp.World3D().add_box([0, 0, 0], [1, 1, 1], rotation=np.ones((3, 3)))


# ---- goals --------------------------------------------------------------------------------------


def test_goal_box_compares_angles_on_the_circle():
    goal = kp.Goal([0.0, 0.0, math.pi - 0.05], tolerance=[0.1, 0.1, 0.1], system=kp.systems.SimpleCar())
    assert goal.contains([0.05, -0.05, -math.pi + 0.04])  # 0.09 across the wrap
    assert not goal.contains([0.05, -0.05, -math.pi + 0.06])
    # Without angle information, the same numbers are far apart.
    assert not kp.Goal([0.0, 0.0, math.pi - 0.05], tolerance=[0.1, 0.1, 0.1]).contains([0.0, 0.0, -math.pi + 0.04])
    assert kp.Goal([0.0, 0.0, math.pi - 0.05], tolerance=[0.1, 0.1, 0.1],
                   angles=[False, False, True]).contains([0.0, 0.0, -math.pi + 0.04])


def test_goal_ball_and_its_errors():
    ball = kp.Goal([1.0, 1.0, 0.0], radius=0.5, system=kp.systems.Unicycle())
    assert ball.contains([1.3, 1.3, 0.0]) and not ball.contains([1.4, 1.4, 0.0])
    assert ball.distance([1.0, 3.0, 0.0]) == pytest.approx(1.5)
    with pytest.raises(ValueError, match="exactly one"):
        kp.Goal([0, 0, 0])
    with pytest.raises(ValueError, match="radius"):
        kp.Goal([0, 0, 0], radius=-1.0)
    with pytest.raises(ValueError, match="not both"):
        kp.Goal([0, 0, 0], radius=1.0, system=kp.systems.Unicycle(), angles=[False, False, True])


# ---- scenarios ----------------------------------------------------------------------------------


@pytest.mark.parametrize("name", kp.scenarios.names())
def test_builtin_scenario_loads_with_a_valid_start_and_goal(name):
    scenario = kp.scenarios.get(name)
    checker = scenario.checker()
    assert checker.is_valid(scenario.start)
    assert scenario.goal.contains(scenario.goal.center)
    assert checker.is_valid(scenario.goal.center)
    assert scenario.name == name and scenario.description


def test_the_library_has_the_issue_scenarios():
    assert set(kp.scenarios.names()) >= {"empty", "bug_trap", "narrow_corridor", "parallel_parking",
                                         "parallel_parking_trailer", "forest", "maze", "point_mass_polygons",
                                         "spacecraft_boxes", "two_link_arm", "second_order_car"}


@pytest.mark.parametrize("name", kp.scenarios.names())
def test_shipped_files_are_what_the_generators_make(name):
    shipped = json.loads((kp.scenarios.data_directory() / f"{name}.json").read_text())
    assert shipped == json.loads(json.dumps(kp.scenarios.generate(name)))


@pytest.mark.parametrize("name", kp.scenarios.names())
def test_builtin_scenario_picture_renders(name, tmp_path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    scenario = kp.scenarios.get(name)
    ax = kp.plot.scenario(scenario)
    path = tmp_path / f"{name}.png"
    ax.figure.savefig(path, dpi=40)
    plt.close(ax.figure)
    assert path.stat().st_size > 1000


def test_scenario_files_follow_the_schema():
    jsonschema = pytest.importorskip("jsonschema")
    schema = json.loads(SCHEMA.read_text())
    jsonschema.Draft202012Validator.check_schema(schema)
    validator = jsonschema.Draft202012Validator(schema)
    for name in kp.scenarios.names():
        validator.validate(json.loads((kp.scenarios.data_directory() / f"{name}.json").read_text()))
        # What save writes follows it too.
        validator.validate(json.loads(kp.scenarios.get(name).to_json()))
    bad = json.loads((kp.scenarios.data_directory() / "empty.json").read_text())
    bad["colour"] = "red"
    assert not validator.is_valid(bad)


def test_parameters_change_the_generated_scenario():
    tight = kp.scenarios.get("parallel_parking", clearance=0.4)
    roomy = kp.scenarios.get("parallel_parking", clearance=3.0)
    # The slot (between the two parked cars, obstacles 2 and 3) is the car's 4.4 plus the clearance.
    def slot(s):
        a, b = s.world.obstacles[2], s.world.obstacles[3]
        return (b["center"][0] - b["size"][0] / 2) - (a["center"][0] + a["size"][0] / 2)
    assert slot(tight) == pytest.approx(4.4 + 0.4)
    assert slot(roomy) == pytest.approx(4.4 + 3.0)
    assert tight.checker().is_valid(tight.goal.center)
    trailer = kp.scenarios.get("parallel_parking_trailer", clearance=0.5)
    assert trailer.system_type == "TrailerCar" and trailer.checker().is_valid(trailer.goal.center)
    a, b = kp.scenarios.get("forest", seed=5), kp.scenarios.get("forest", seed=6)
    assert a.world.obstacles[0]["center"].tolist() != b.world.obstacles[0]["center"].tolist()
    assert kp.scenarios.get("forest", seed=5).world.obstacles[0]["center"].tolist() == a.world.obstacles[0]["center"].tolist()
    with pytest.raises(ValueError, match="unknown scenario"):
        kp.scenarios.get("nowhere")
    with pytest.raises(TypeError, match="forest"):
        kp.scenarios.get("forest", clearance=1.0)


def test_scenario_from_python_objects_saves_and_loads(tmp_path):
    world = kp.World2D()
    world.add_polygon([[4, 4], [6, 4], [6, 6], [5, 5], [4, 6]])  # non-convex
    world.add_circle([2, 7], 0.5)
    car = kp.systems.SimpleCar(speeds="reeds_shepp")
    scenario = kp.Scenario(car, world, None, [1.0, 1.0, 0.0], {"center": [8.0, 8.0, 0.0], "radius": 0.5},
                           ([0, 0, -math.pi], [10, 10, math.pi]), name="mine", time_limit=3.0)
    path = tmp_path / "mine.json"
    scenario.save(path)
    loaded = kp.Scenario.load(path)
    assert loaded.name == "mine" and loaded.time_limit == 3.0
    assert loaded.system_type == "SimpleCar" and repr(loaded.system).startswith("SimpleCar(")
    np.testing.assert_array_equal(loaded.start, scenario.start)
    assert loaded.goal.radius == 0.5
    assert len(loaded.world) == 2
    np.testing.assert_allclose(loaded.world.obstacles[1]["center"], [2, 7])
    # The point mass: an Integrators system round-trips through the file as well.
    pm = kp.Scenario(kp.systems.Integrators(order=2, dim=2), world, kp.Robot.circle(0.2), [1, 1, 0, 0],
                     kp.Goal([8, 8, 0, 0], tolerance=[0.5, 0.5, 1, 1]), ([0, 0, -1, -1], [10, 10, 1, 1]))
    pm.save(tmp_path / "pm.json")
    again = kp.Scenario.load(tmp_path / "pm.json")
    assert again.system.order == 2 and again.system.dim == 2
    assert again.checker().is_valid([1, 1, 0, 0])


def test_malformed_scenarios_name_the_file_and_field(tmp_path):
    base = json.loads((kp.scenarios.data_directory() / "bug_trap.json").read_text())

    def error_of(document):
        path = tmp_path / "bad.json"
        path.write_text(json.dumps(document))
        with pytest.raises(ValueError) as info:
            kp.Scenario.load(path)
        assert isinstance(info.value, kp.ScenarioError)
        return str(info.value)

    missing = dict(base)
    del missing["goal"]
    assert error_of(missing).endswith("bad.json: goal: missing required field")
    wrong = json.loads(json.dumps(base))
    wrong["start"][1] = "ten"
    assert "bad.json: start[1]: must be a number" in error_of(wrong)
    unknown = json.loads(json.dumps(base))
    unknown["system"]["type"] = "Zeppelin"
    assert "system.type: unknown system 'Zeppelin'" in error_of(unknown)
    crossing = json.loads(json.dumps(base))
    crossing["world"]["obstacles"][0]["vertices"] = [[0, 0], [2, 2], [2, 0], [0, 2]]
    assert "world.obstacles[0].vertices: Polygon" in error_of(crossing)
    collide = json.loads(json.dumps(base))
    collide["start"] = [14.0, 10.0, 0.0]  # in the wall at the trap's closed end
    assert "start: the robot at the start state is in collision" in error_of(collide)
    extra = json.loads(json.dumps(base))
    extra["robot"]["colour"] = "red"
    assert "robot.colour: unknown field" in error_of(extra)
    with pytest.raises(ValueError, match="invalid JSON"):
        kp.Scenario.from_json("{", source="x.json")
