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
"""

from ._core import lattice as _compiled

Primitives = _compiled.Primitives
MotionPrimitive = _compiled.MotionPrimitive

__all__ = ["Primitives", "MotionPrimitive"]
