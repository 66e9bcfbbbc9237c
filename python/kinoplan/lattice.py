"""Motion-primitive lattices for wheeled robots (Section 14.2.3).

A :class:`Primitives` set holds, for each of K headings, primitives that leave a cell's centre and
end exactly on another lattice state; ``kp.plan(scenario, planner="lattice-primitives")`` plans on
such a lattice over the scenario's world. Sets are generated with the Dubins curves as the BVP
solver and saved and loaded as SBPL ``.mprim`` files::

    import kinoplan as kp
    car = kp.scenarios.get("bug_trap").system
    prims = kp.lattice.Primitives.generate(car, headings=72, resolution=0.1)
    prims.save("car.mprim")
    kp.lattice.Primitives.load("car.mprim").from_heading(0)[0].poses   # (N, 3) poses
    kp.plot.primitives(prims, heading=0)

On a map (a ROS map_server PGM, an array, or a World2D rasterised), :class:`MapPlanner` sets the
lattice up once and answers queries with weighted A* or ARA*::

    grid = kp.lattice.OccupancyGrid.load_pgm("map.pgm", resolution=0.05)
    prims = kp.lattice.Primitives.generate(turning_radius=0.8, reverse=True, resolution=0.05)
    planner = kp.lattice.MapPlanner(grid, prims, kp.Robot.box([0.9, 0.6]))
    path = planner.plan([1.0, 1.0, 0.0], [20.0, 5.0, 1.57], weight=2.0)
    path.poses, path.curves, path.cost
"""

from ._core import lattice as _compiled

Primitives = _compiled.Primitives
MotionPrimitive = _compiled.MotionPrimitive
OccupancyGrid = _compiled.OccupancyGrid
MapPlanner = _compiled.MapPlanner
LatticePath = _compiled.LatticePath

__all__ = ["Primitives", "MotionPrimitive", "OccupancyGrid", "MapPlanner", "LatticePath"]
