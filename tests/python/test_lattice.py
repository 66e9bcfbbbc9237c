"""kp.lattice.Primitives: every primitive ends exactly on a lattice state, is no shorter than the
optimal curve between its ends, the set is symmetric under quarter turns, files round-trip, and
bad input raises ValueError/TypeError."""

import math

import numpy as np
import pytest

import kinoplan as kp


def car(name):
    return kp.scenarios.get(name).system


@pytest.mark.parametrize("name,reverse", [("bug_trap", False), ("parallel_parking", True)])
def test_primitives_end_on_the_lattice_and_beat_no_optimal_curve(name, reverse):
    system = car(name)
    prims = kp.lattice.Primitives.generate(system, headings=16, resolution=0.25)
    rho = prims.turning_radius
    assert prims.reverse == reverse and prims.headings == 16 and prims.resolution == 0.25
    assert rho == pytest.approx(system.wheelbase / math.tan(system.max_steer), rel=1e-12)
    assert len(prims) == sum(len(prims.from_heading(k)) for k in range(16))
    distance = kp.curves.reeds_shepp_distance if reverse else kp.curves.dubins_distance
    for k in range(16):
        for p in prims.from_heading(k):
            assert p.start_heading == k
            end = np.array([p.offset[0] * 0.25, p.offset[1] * 0.25, prims.heading_angle(p.end_heading)])
            start = np.array([0.0, 0.0, prims.heading_angle(k)])
            assert p.poses[0] == pytest.approx(start, abs=1e-12)
            assert p.poses[-1][:2] == pytest.approx(end[:2], abs=1e-9)
            assert math.remainder(p.poses[-1][2] - end[2], 2 * math.pi) == pytest.approx(0.0, abs=1e-9)
            # No path of the car between the two poses is shorter than the optimal curve.
            assert p.length >= float(distance(start, end, radius=rho)[0]) * (1 - 1e-9)
            assert p.curve is not None and p.curve.length == pytest.approx(p.length, rel=1e-12)
            assert p.cost == pytest.approx(p.length * (prims.reverse_cost if p.reverse else 1.0))
            # Consecutive poses at most r / 2 of arc apart.
            assert np.all(np.hypot(*np.diff(p.poses[:, :2], axis=0).T) <= 0.125 + 1e-9)
    assert any(p.reverse for p in prims.from_heading(0)) == reverse


def test_quarter_turns_map_the_set_onto_itself():
    prims = kp.lattice.Primitives.generate(turning_radius=1.0, headings=16, resolution=0.2, reverse=True)
    for k in range(4):
        base, turned = prims.from_heading(k), prims.from_heading(k + 4)
        assert len(base) == len(turned)
        for a, b in zip(base, turned):
            assert (b.offset[0], b.offset[1]) == (-a.offset[1], a.offset[0])
            assert b.end_heading == (a.end_heading + 4) % 16 and b.reverse == a.reverse
            assert b.length == pytest.approx(a.length, rel=1e-12)


def test_save_and_load_round_trip(tmp_path):
    prims = kp.lattice.Primitives.generate(car("parallel_parking"), headings=8, resolution=0.5, short_length=1.5)
    path = tmp_path / "car.mprim"
    prims.save(str(path))
    text = path.read_text()
    assert text.startswith("resolution_m: 0.5")
    assert "numberofangles: 8" in text
    back = kp.lattice.Primitives.load(str(path))
    assert len(back) == len(prims) and back.turning_radius == pytest.approx(prims.turning_radius, rel=1e-15)
    for k in range(8):
        for a, b in zip(prims.from_heading(k), back.from_heading(k)):
            assert a.offset == b.offset and a.end_heading == b.end_heading and a.reverse == b.reverse
            assert a.length == pytest.approx(b.length, rel=1e-15)
            assert np.allclose(a.poses, b.poses, atol=1e-12)


def test_bad_input_raises(tmp_path):
    with pytest.raises(ValueError, match="headings must be a multiple of 4"):
        kp.lattice.Primitives.generate(turning_radius=1.0, headings=30)
    with pytest.raises(ValueError, match="resolution"):
        kp.lattice.Primitives.generate(turning_radius=1.0, resolution=-0.1)
    with pytest.raises(ValueError, match="turning_radius"):
        kp.lattice.Primitives.generate(turning_radius=math.nan)
    with pytest.raises(ValueError, match="give a SimpleCar or turning_radius"):
        kp.lattice.Primitives.generate()
    with pytest.raises(TypeError, match="system must be a kinoplan.SimpleCar"):
        kp.lattice.Primitives.generate(kp.systems.Unicycle())
    with pytest.raises(ValueError, match="heading 9 is not in"):
        kp.lattice.Primitives.generate(turning_radius=1.0, headings=8, resolution=0.5).from_heading(9)
    prims = kp.lattice.Primitives.generate(turning_radius=1.0, headings=8, resolution=0.5)
    path = tmp_path / "bad.mprim"
    prims.save(str(path))
    path.write_text(path.read_text().replace("numberofangles: 8", "numberofangles: x", 1))
    with pytest.raises(ValueError, match="bad.mprim"):
        kp.lattice.Primitives.load(str(path))
    with pytest.raises(ValueError, match="cannot open"):
        kp.lattice.Primitives.load(str(tmp_path / "missing.mprim"))


def test_plot_primitives():
    pytest.importorskip("matplotlib")
    import matplotlib

    matplotlib.use("Agg")
    prims = kp.lattice.Primitives.generate(car("parallel_parking"), headings=16, resolution=0.25)
    ax = kp.plot.primitives(prims, heading=1)
    assert len(ax.lines) >= 2 * len(prims.from_heading(1))
    ax = kp.plot.primitives(prims, heading=None, grid=False)
    assert "16" in ax.get_title()


def warehouse():
    """A 12 x 8 m world with two shelves, its grid at 0.1 m, and a scenario over it whose checker
    tests poses against the polygonal world (FCL), independently of the grid."""
    world = kp.World2D()
    world.add_box([4.0, 3.0], [0.6, 4.0])
    world.add_box([8.0, 5.0], [0.6, 4.0])
    grid = kp.lattice.OccupancyGrid.from_world(world, [0.0, 0.0], [12.0, 8.0], 0.1)
    robot = kp.Robot.box([0.6, 0.4])
    car = kp.systems.SimpleCar(wheelbase=0.5, max_steer=0.5, speeds="reeds_shepp")
    scenario = kp.Scenario(system=car, world=world, robot=robot, start=[1.0, 1.0, 0.0],
                           goal={"center": [11.0, 7.0, 1.5], "radius": 0.5},
                           bounds={"lower": [0.0, 0.0, -math.pi], "upper": [12.0, 8.0, math.pi]})
    return world, grid, robot, car, scenario


def test_map_planner_plans_collision_free_paths_no_shorter_than_reeds_shepp():
    world, grid, robot, car, scenario = warehouse()
    assert grid.cells.shape == (80, 120) and grid.cells.sum() > 0
    prims = kp.lattice.Primitives.generate(car, headings=16, resolution=0.1)
    planner = kp.lattice.MapPlanner(grid, prims, robot)
    checker = scenario.checker()
    for weight, analytic in [(1.0, False), (2.0, True)]:
        path = planner.plan([1.05, 1.05, 0.0], [11.05, 7.05, math.pi / 2], weight=weight,
                            analytic_expansion=analytic)
        assert path, path.message
        poses = path.poses
        # Every pose free in the polygonal world, and on the grid.
        for q in poses:
            assert checker.is_valid(q)
            assert grid.footprint_free(robot, q)
        start, goal = path.states[0], path.states[-1]
        a = np.array([(start[0] + 0.5) * 0.1, (start[1] + 0.5) * 0.1, prims.heading_angle(int(start[2]))])
        b = np.array([(goal[0] + 0.5) * 0.1, (goal[1] + 0.5) * 0.1, prims.heading_angle(int(goal[2]))])
        assert poses[0] == pytest.approx(a, abs=1e-9)
        # No path of the car is shorter than the Reeds-Shepp path between its ends.
        rho = prims.turning_radius
        assert path.length >= float(kp.curves.reeds_shepp_distance(a, b, radius=rho)[0]) * (1 - 1e-9)
        assert path.cost >= path.length - 1e-9
        assert path.expansions > 0 and path.seconds > 0
    # ARA*: plans of falling cost, the last at weight 1.
    path = planner.plan([1.05, 1.05, 0.0], [11.05, 7.05, math.pi / 2], weight=3.0, anytime=True, time_limit=30.0)
    costs = [c for _, c, _ in path.improvements]
    assert path and all(b <= a + 1e-12 for a, b in zip(costs, costs[1:]))
    assert path.improvements[-1][2] == 1.0


def test_map_planner_bad_input():
    _, grid, robot, car, _ = warehouse()
    prims = kp.lattice.Primitives.generate(car, headings=8, resolution=0.2)
    with pytest.raises(ValueError, match="resolution"):
        kp.lattice.MapPlanner(grid, prims, robot)
    prims = kp.lattice.Primitives.generate(car, headings=8, resolution=0.1)
    planner = kp.lattice.MapPlanner(grid, prims, robot)
    with pytest.raises(ValueError, match="not on the map"):
        planner.plan([1.0, 1.0, 0.0], [20.0, 1.0, 0.0])
    with pytest.raises(ValueError, match="weight must be >= 1"):
        planner.plan([1.0, 1.0, 0.0], [5.0, 1.0, 0.0], weight=0.5)
    with pytest.raises(ValueError, match="start"):
        planner.plan([math.nan, 1.0, 0.0], [5.0, 1.0, 0.0])
    with pytest.raises(ValueError, match="2-D array"):
        kp.lattice.OccupancyGrid(np.zeros(5), 0.1)
    with pytest.raises(ValueError, match="resolution"):
        kp.lattice.OccupancyGrid(np.zeros((5, 5)), -0.1)
    # In collision: a failure with a message, not an exception.
    path = planner.plan([4.0, 3.0, 0.0], [1.0, 1.0, 0.0])
    assert not path and "collision" in path.message


def test_occupancy_grid_from_an_array_and_a_pgm(tmp_path):
    cells = np.zeros((4, 6), dtype=bool)
    cells[0, 5] = True  # bottom row, last column
    grid = kp.lattice.OccupancyGrid(cells, 0.5, origin=[1.0, 2.0])
    assert (grid.width, grid.height, grid.resolution) == (6, 4, 0.5)
    assert np.array_equal(grid.cells, cells.astype(np.uint8))
    assert grid.clearance(5, 0) == 0.0 and grid.clearance(0, 3) == pytest.approx(0.5)  # next to the outside
    # The same map as a PGM image: first image row = top of the map; black (0) = occupied.
    image = np.where(cells[::-1], 0, 254).astype(np.uint8)
    path = tmp_path / "map.pgm"
    path.write_bytes(b"P5\n6 4\n255\n" + image.tobytes())
    loaded = kp.lattice.OccupancyGrid.load_pgm(str(path), 0.5)
    assert np.array_equal(loaded.cells, grid.cells)
