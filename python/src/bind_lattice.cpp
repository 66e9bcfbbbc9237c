// Python bindings of the motion-primitive lattices of Section 14.2.3 (kinoplan.lattice): primitive
// sets (Dubins BVPs, SBPL .mprim files), occupancy grids, and the lattice planner over a map.

#include <pybind11/numpy.h>

#include <algorithm>
#include <cstdint>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include <kinoplan/collision/occupancy.hpp>
#include <kinoplan/planners/primitive_lattice.hpp>
#include <kinoplan/planners/primitives.hpp>

#include "bind_system.hpp"

namespace kinoplan::python {

namespace {

using planners::MotionPrimitive;
using planners::PrimitiveOptions;
using planners::PrimitiveSet;
using collision::OccupancyGrid;
using planners::LatticePath;
using planners::PrimitiveLattice;

/// The rigid footprint of a planar Robot (one body at the pose q[0..2]).
const collision::Footprint& rigid_footprint(const Robot& robot, const char* where) {
  const auto* planar = std::get_if<collision::Robot2D>(&robot.robot);
  if (!planar || planar->linkage() != collision::Linkage::rigid || planar->body_count() != 1)
    check::fail(where, "robot must be one rigid planar body (Robot.circle, Robot.box or Robot.polygon)");
  return planar->body(0);
}

Eigen::Vector3d pose3(const Eigen::VectorXd& q, const char* where, const char* name) {
  check::dimension(q.size(), 3, where, name);
  return {q(0), q(1), q(2)};
}

/// Rows from the bottom of the map: a NumPy array's row 0 is y's first cell row.
OccupancyGrid grid_from_array(const py::array_t<std::uint8_t, py::array::c_style | py::array::forcecast>& occupied,
                              double resolution, const Eigen::Vector2d& origin) {
  if (occupied.ndim() != 2) check::fail("OccupancyGrid", "occupied must be a 2-D array (height, width)");
  const auto h = static_cast<int>(occupied.shape(0)), w = static_cast<int>(occupied.shape(1));
  std::vector<std::uint8_t> cells(occupied.data(), occupied.data() + occupied.size());
  return OccupancyGrid(w, h, resolution, origin, std::move(cells));
}

/// An (N, 3) NumPy-ready matrix of N 3-vectors (poses, lattice states).
template <class Scalar>
Eigen::Matrix<Scalar, Eigen::Dynamic, 3, Eigen::RowMajor> rows(const std::vector<Eigen::Matrix<Scalar, 3, 1>>& v) {
  Eigen::Matrix<Scalar, Eigen::Dynamic, 3, Eigen::RowMajor> out(static_cast<Eigen::Index>(v.size()), 3);
  for (std::size_t i = 0; i < v.size(); ++i) out.row(static_cast<Eigen::Index>(i)) = v[i].transpose();
  return out;
}

}  // namespace

void bind_lattice(py::module_& m) {
  using namespace pybind11::literals;
  py::class_<MotionPrimitive>(m, "MotionPrimitive", R"doc(
One motion primitive of a lattice: from heading ``start_heading`` at a cell's centre to the cell
``offset`` (dx, dy) cells away with heading ``end_heading``, the same from every cell.)doc")
      .def_readonly("start_heading", &MotionPrimitive::start_heading, "k, the start heading's index")
      .def_readonly("end_heading", &MotionPrimitive::end_heading, "j, the end heading's index")
      .def_property_readonly(
          "offset", [](const MotionPrimitive& p) { return py::make_tuple(p.offset.x(), p.offset.y()); },
          "(dx, dy): the end cell relative to the start cell")
      .def_readonly("length", &MotionPrimitive::length, "arc length of the reference point (m)")
      .def_readonly("cost", &MotionPrimitive::cost, "length, times the reverse cost when backward")
      .def_readonly("reverse", &MotionPrimitive::reverse, "driven backward")
      .def_property_readonly("poses", [](const MotionPrimitive& p) { return rows(p.poses); },
                             "(N, 3) poses (x, y, theta) relative to the start cell's centre, at most r / 2 apart")
      .def_readonly("curve", &MotionPrimitive::curve, "the CurvePath it follows from (0, 0, theta_k), or None")
      .def("__repr__", [](const MotionPrimitive& p) {
        return "MotionPrimitive(" + std::to_string(p.start_heading) + " -> " + std::to_string(p.end_heading) +
               ", offset=(" + std::to_string(p.offset.x()) + ", " + std::to_string(p.offset.y()) +
               "), length=" + check::format_number(p.length) + (p.reverse ? ", reverse" : "") + ")";
      });

  py::class_<OccupancyGrid>(m, "OccupancyGrid", R"doc(
An occupancy grid: cells of side ``resolution``, the lower-left corner of cell (0, 0) at
``origin``; everything outside counts as occupied. ``occupied`` is a (height, width) array whose
row j is the cells at y in [y0 + j r, y0 + (j + 1) r] (row 0 at the bottom: flip an image's rows).)doc")
      .def(py::init(&grid_from_array), "occupied"_a, "resolution"_a, "origin"_a = Eigen::Vector2d::Zero())
      .def_static(
          "load_pgm",
          [](const std::string& path, double resolution, const Eigen::Vector2d& origin, double free_threshold,
             bool negate) { return OccupancyGrid::load_pgm(path, resolution, origin, free_threshold, negate); },
          "path"_a, "resolution"_a, "origin"_a = Eigen::Vector2d::Zero(), "free_threshold"_a = 0.196,
          "negate"_a = false,
          "A ROS map_server image (PGM): a cell is free when its occupancy (255 - value) / 255 is below free_threshold.")
      .def_static(
          "from_world",
          [](const collision::World2D& world, const Eigen::Vector2d& lower, const Eigen::Vector2d& upper,
             double resolution) { return OccupancyGrid::from_world(world, lower, upper, resolution); },
          "world"_a, "lower"_a, "upper"_a, "resolution"_a,
          "The world rasterised over [lower, upper]: a cell is occupied when its square meets an obstacle.")
      .def_property_readonly("width", &OccupancyGrid::width)
      .def_property_readonly("height", &OccupancyGrid::height)
      .def_property_readonly("resolution", &OccupancyGrid::resolution)
      .def_property_readonly("origin", [](const OccupancyGrid& g) { return Eigen::Vector2d(g.origin()); })
      .def_property_readonly(
          "cells",
          [](const OccupancyGrid& g) {
            py::array_t<std::uint8_t> out({g.height(), g.width()});
            std::copy(g.cells().begin(), g.cells().end(), out.mutable_data());
            return out;
          },
          "(height, width) array, 1 = occupied, row 0 at the bottom")
      .def("clearance", &OccupancyGrid::clearance, "i"_a, "j"_a,
           "Distance from cell (i, j)'s centre to the nearest occupied (or outside) cell's centre.")
      .def(
          "footprint_free",
          [](const OccupancyGrid& g, const Robot& robot, const Eigen::VectorXd& pose) {
            const auto pieces = collision::convex_pieces(rigid_footprint(robot, "OccupancyGrid.footprint_free").shape());
            const Eigen::Vector3d p = pose3(pose, "OccupancyGrid.footprint_free", "pose");
            check::finite(p, "OccupancyGrid.footprint_free", "pose");
            return g.footprint_free(pieces, p);
          },
          "robot"_a, "pose"_a, "Whether the robot at pose (x, y, theta) meets no occupied cell.");

  py::class_<LatticePath>(m, "LatticePath", "The answer of MapPlanner.plan.")
      .def_readonly("solved", &LatticePath::solved)
      .def_readonly("message", &LatticePath::message)
      .def_readonly("cost", &LatticePath::cost, "sum of the primitives' costs")
      .def_readonly("length", &LatticePath::length, "path length (m)")
      .def_property_readonly(
          "states",
          [](const LatticePath& p) { return rows(p.states); },
          "(N, 3) lattice states (cell i, cell j, heading k), start first")
      .def_property_readonly(
          "poses",
          [](const LatticePath& p) { return rows(p.poses); },
          "(M, 3) poses along the path in the map's frame")
      .def_readonly("curves", &LatticePath::curves, "the primitives' curves in the map's frame (then the analytic one)")
      .def_readonly("analytic", &LatticePath::analytic, "the last curve is an analytic expansion")
      .def_property_readonly(
          "improvements",
          [](const LatticePath& p) {
            py::list out;
            for (const auto& i : p.improvements) out.append(py::make_tuple(i.seconds, i.cost, i.weight));
            return out;
          },
          "(seconds, cost, weight) of each plan found (ARA*: several)")
      .def_readonly("expansions", &LatticePath::expansions)
      .def_readonly("generated", &LatticePath::generated)
      .def_readonly("seconds", &LatticePath::seconds)
      .def("__bool__", [](const LatticePath& p) { return p.solved; });

  py::class_<PrimitiveLattice>(m, "MapPlanner", R"doc(
A motion-primitive lattice over an occupancy grid for a rigid robot (Section 14.2.3, the planner of
SBPL and Nav2's Smac lattice planner): weighted A* or ARA* with the max of a Dubins/Reeds-Shepp
table and an obstacle-aware grid heuristic. Set up once per map (swaths, tables), then queried.

Example::

    grid = kp.lattice.OccupancyGrid.load_pgm("map.pgm", resolution=0.05)
    prims = kp.lattice.Primitives.generate(turning_radius=0.8, reverse=True, headings=72, resolution=0.05)
    planner = kp.lattice.MapPlanner(grid, prims, kp.Robot.box([0.9, 0.6]))
    path = planner.plan([1.0, 1.0, 0.0], [20.0, 5.0, 1.57], weight=2.0)
    path.poses, path.cost)doc")
      .def(py::init([](const OccupancyGrid& grid, const PrimitiveSet& primitives, const Robot& robot, int table_cells,
                       int grid_factor) {
             return PrimitiveLattice(grid, primitives, rigid_footprint(robot, "MapPlanner"), table_cells, grid_factor);
           }),
           "grid"_a, "primitives"_a, "robot"_a, "table_cells"_a = 48, "grid_factor"_a = 0,
           "Raises ValueError when the primitives' resolution is not the grid's, or for a robot that is not rigid.")
      .def(
          "plan",
          [](PrimitiveLattice& lattice, const Eigen::VectorXd& start, const Eigen::VectorXd& goal, double weight,
             double time_limit, bool anytime, double weight_step, bool analytic_expansion,
             double goal_heading_tolerance, std::uint64_t max_expansions) {
            planners::LatticeQueryOptions o;
            o.weight = weight;
            o.time_limit = time_limit;
            o.anytime = anytime;
            o.weight_step = weight_step;
            o.analytic_expansion = analytic_expansion;
            o.goal_heading_tolerance = goal_heading_tolerance;
            o.max_expansions = max_expansions;
            const Eigen::Vector3d a = pose3(start, "MapPlanner.plan", "start");
            const Eigen::Vector3d b = pose3(goal, "MapPlanner.plan", "goal");
            py::gil_scoped_release release;
            return lattice.plan(a, b, o);
          },
          "start"_a, "goal"_a, py::kw_only(), "weight"_a = 1.0, "time_limit"_a = 10.0, "anytime"_a = false,
          "weight_step"_a = 0.5, "analytic_expansion"_a = true, "goal_heading_tolerance"_a = 0.0,
          "max_expansions"_a = 100'000'000,
          R"doc(The least-cost lattice path (within `weight` of it) from the start's lattice state (its cell
and nearest heading) to the goal's. anytime: ARA*, the weight lowered by weight_step after each
plan down to 1 or the time limit (no analytic expansion). analytic_expansion: try the exact
Dubins/Reeds-Shepp curve to the goal now and then (faster; the plan is then no longer the
lattice's optimum). Raises ValueError for poses not finite or off the map, weight < 1, a
non-positive time limit.)doc")
      .def("state_free", &PrimitiveLattice::state_free, "state"_a, "Whether the robot at lattice state (i, j, k) is free.")
      .def_property_readonly("primitives", &PrimitiveLattice::primitives, py::return_value_policy::reference_internal);

  py::class_<PrimitiveSet>(m, "Primitives", R"doc(
A set of motion primitives for every heading of an (x, y, theta) lattice (Section 14.2.3): cells of
side ``resolution``, ``headings`` angles 2 pi k / K, each primitive a Dubins (or, backward,
Reeds-Shepp) curve of radius ``turning_radius`` ending exactly on a lattice state.

Example::

    import kinoplan as kp
    car = kp.scenarios.get("bug_trap").system
    prims = kp.lattice.Primitives.generate(car, headings=72, resolution=0.1)
    prims.save("car.mprim")              # SBPL's .mprim text, plus kinoplan's curve block
    same = kp.lattice.Primitives.load("car.mprim")
    kp.plot.primitives(prims, heading=0))doc")
      .def_static(
          "generate",
          [](const py::object& system, int headings, double resolution, std::optional<double> turning_radius,
             std::optional<bool> reverse, double length, int max_heading_change, double reverse_cost,
             double short_length) {
            PrimitiveOptions o;
            o.headings = headings;
            o.resolution = resolution;
            o.length = length;
            o.max_heading_change = max_heading_change;
            o.reverse_cost = reverse_cost;
            o.short_length = short_length;
            if (!system.is_none()) {
              if (!py::isinstance<systems::SimpleCar>(system))
                throw py::type_error("Primitives.generate: system must be a kinoplan.SimpleCar or None, got " +
                                     std::string(py::str(py::type::of(system).attr("__name__"))));
              const auto& car = system.cast<const systems::SimpleCar&>();
              if (car.parameters().speeds == systems::CarSpeeds::tricycle)
                check::fail("Primitives.generate", "the tricycle has no curve family to generate primitives with");
              o.turning_radius = car.minimum_turning_radius();
              o.reverse = car.parameters().speeds != systems::CarSpeeds::dubins;
            } else if (!turning_radius) {
              check::fail("Primitives.generate", "give a SimpleCar or turning_radius");
            }
            if (turning_radius) o.turning_radius = *turning_radius;
            if (reverse) o.reverse = *reverse;
            py::gil_scoped_release release;
            return PrimitiveSet::generate(o);
          },
          "system"_a = py::none(), py::kw_only(), "headings"_a = 72, "resolution"_a = 0.1,
          "turning_radius"_a = py::none(), "reverse"_a = py::none(), "length"_a = 0.0, "max_heading_change"_a = 0,
          "reverse_cost"_a = 2.0, "short_length"_a = 0.0,
          R"doc(The primitives of a lattice (docs/planners.md, "Motion-primitive lattices").

system: a SimpleCar (its turning radius L / tan(phi_max); backward primitives unless it has
Dubins speeds), or None with turning_radius given. headings: K, a multiple of 4. resolution: the
cell side r (m). length: the target primitive length (0: max(8 r, 3 rho 2 pi / K)).
max_heading_change: in heading steps (0: what radius rho allows over the length).
reverse_cost: cost factor (>= 1) of backward primitives. short_length: also short primitives of
about this length (0: none). Raises ValueError for a heading count that is not a multiple of 4 and
non-positive or non-finite sizes.)doc")
      .def_static(
          "load", [](const std::string& path) { return PrimitiveSet::load(path); }, "path"_a,
          "Reads a .mprim file (SBPL's, with or without kinoplan's block). Raises ValueError naming the file and field "
          "for a malformed file, one of another heading count, or primitives that do not end on their end poses.")
      .def(
          "save", [](const PrimitiveSet& s, const std::string& path) { s.save(path); }, "path"_a,
          "Writes SBPL's .mprim text followed by kinoplan's block (turning radius, reverse cost, curves).")
      .def_property_readonly("headings", &PrimitiveSet::headings, "K")
      .def_property_readonly("resolution", &PrimitiveSet::resolution, "r (m)")
      .def_property_readonly("turning_radius", &PrimitiveSet::turning_radius, "rho (m; 0 if the file had no block)")
      .def_property_readonly("reverse", &PrimitiveSet::reverse, "whether the set has backward primitives")
      .def_property_readonly("reverse_cost", &PrimitiveSet::reverse_cost, "cost factor of backward primitives")
      .def("from_heading", &PrimitiveSet::from, "k"_a, py::return_value_policy::reference_internal,
           "The primitives leaving heading k (ValueError outside [0, headings)).")
      .def("heading_angle", py::overload_cast<int>(&PrimitiveSet::heading_angle, py::const_), "k"_a,
           "theta_k = 2 pi k / K")
      .def("__len__", &PrimitiveSet::size)
      .def("__repr__", [](const PrimitiveSet& s) {
        return "Primitives(" + std::to_string(s.size()) + " primitives, headings=" + std::to_string(s.headings()) +
               ", resolution=" + check::format_number(s.resolution()) +
               ", turning_radius=" + check::format_number(s.turning_radius()) + (s.reverse() ? ", reverse" : "") + ")";
      });
}

}  // namespace kinoplan::python
