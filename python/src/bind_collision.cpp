// Python bindings of issue 5: worlds, robots, goal regions, validity checkers and scenarios.
#include "bind_system.hpp"

#include <pybind11/numpy.h>

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include <kinoplan/collision/default_robots.hpp>
#include <kinoplan/io/scenario.hpp>

namespace kinoplan::python {
namespace {

using namespace pybind11::literals;
using collision::Body3D;
using collision::Footprint;
using collision::Robot2D;
using collision::Shape2D;
using collision::Shape3D;
using collision::World2D;
using collision::World3D;
using io::Scenario;
using io::ScenarioRobot;
using io::ScenarioSystem;
using io::ScenarioWorld;

py::module_ systems_module() { return py::module_::import("kinoplan._core").attr("systems"); }

/// A bound system object as one of the scenario systems. Integrators is a wrapper type of
/// bind_integrator_chains.cpp: rebuilt from its order, dimension and bound.
ScenarioSystem to_scenario_system(py::handle obj, const char* where) {
  if (py::isinstance<systems::Unicycle>(obj)) return obj.cast<systems::Unicycle>();
  if (py::isinstance<systems::SimpleCar>(obj)) return obj.cast<systems::SimpleCar>();
  if (py::isinstance<systems::DifferentialDrive>(obj)) return obj.cast<systems::DifferentialDrive>();
  if (py::isinstance<systems::TrailerCar>(obj)) return obj.cast<systems::TrailerCar>();
  if (py::isinstance<systems::RigidBody3D>(obj)) return obj.cast<systems::RigidBody3D>();
  if (py::isinstance<systems::TwoLinkArm>(obj)) return obj.cast<systems::TwoLinkArm>();
  if (py::isinstance<systems::PlanarArm>(obj)) return obj.cast<systems::PlanarArm>();
  if (py::isinstance<systems::SecondOrderCar>(obj)) return obj.cast<systems::SecondOrderCar>();
  if (py::isinstance(obj, systems_module().attr("Integrators"))) {
    const auto upper = obj.attr("action_upper").cast<Eigen::VectorXd>();
    return systems::IntegratorChain<>(obj.attr("order").cast<int>(), obj.attr("dim").cast<int>(), upper(0));
  }
  std::string names;
  for (const auto& n : io::system_type_names()) names += (names.empty() ? "" : ", ") + n;
  throw py::type_error(std::string(where) + ": system must be one of kinoplan.systems." + names + "; got " +
                       std::string(py::str(py::type::of(obj).attr("__name__"))));
}

py::object from_scenario_system(const ScenarioSystem& system) {
  return std::visit(
      [](const auto& s) -> py::object {
        using S = std::decay_t<decltype(s)>;
        if constexpr (std::is_same_v<S, systems::IntegratorChain<>>) {
          return systems_module().attr("Integrators")("order"_a = s.order(), "dim"_a = s.dim(),
                                                      "u_max"_a = s.action_set().upper()(0));
        } else {
          return py::cast(s);
        }
      },
      system);
}

Topology topology_of(const ScenarioSystem& system) {
  return std::visit([](const auto& s) { return Topology(s.topology()); }, system);
}

// ---- shapes -----------------------------------------------------------------------------------

std::vector<Eigen::Vector2d> points2(const Eigen::MatrixXd& m, const char* where, const char* name) {
  if (m.cols() != 2)
    check::fail(where, std::string(name) + " must have shape (n, 2), got (" + std::to_string(m.rows()) + ", " +
                           std::to_string(m.cols()) + ")");
  std::vector<Eigen::Vector2d> out;
  for (Eigen::Index i = 0; i < m.rows(); ++i) out.emplace_back(m(i, 0), m(i, 1));
  return out;
}

Eigen::Matrix3d rotation_from(const py::object& rotation, const char* where) {
  if (rotation.is_none()) return Eigen::Matrix3d::Identity();
  const auto m = rotation.cast<Eigen::MatrixXd>();
  if (m.rows() == 3 && m.cols() == 3) return m;
  if (m.size() == 4) {
    const Eigen::VectorXd h = Eigen::Map<const Eigen::VectorXd>(m.data(), 4);
    check::finite(h, where, "rotation");
    if (!(h.norm() > 1e-12)) check::fail(where, "rotation quaternion must be non-zero");
    return systems::RigidBody3D::rotation(h(0), h(1), h(2), h(3));
  }
  check::fail(where, "rotation must be a 3 x 3 matrix or a quaternion (a, b, c, d), scalar first");
}

py::dict shape2_dict(const Shape2D& shape) {
  return std::visit(
      [](const auto& s) -> py::dict {
        using T = std::decay_t<decltype(s)>;
        if constexpr (std::is_same_v<T, collision::Circle>) {
          return py::dict("type"_a = "circle", "center"_a = Eigen::Vector2d(s.center()), "radius"_a = s.radius());
        } else if constexpr (std::is_same_v<T, collision::OrientedBox>) {
          return py::dict("type"_a = "box", "center"_a = Eigen::Vector2d(s.center()), "size"_a = Eigen::Vector2d(s.size()),
                          "angle"_a = s.angle());
        } else {
          Eigen::MatrixXd v(static_cast<Eigen::Index>(s.vertices().size()), 2);
          for (std::size_t i = 0; i < s.vertices().size(); ++i) v.row(static_cast<Eigen::Index>(i)) = s.vertices()[i].transpose();
          return py::dict("type"_a = "polygon", "vertices"_a = v);
        }
      },
      shape);
}

py::dict shape3_dict(const Shape3D& shape) {
  return std::visit(
      [](const auto& s) -> py::dict {
        using T = std::decay_t<decltype(s)>;
        if constexpr (std::is_same_v<T, collision::Box3>) {
          return py::dict("type"_a = "box", "center"_a = Eigen::Vector3d(s.center()), "size"_a = Eigen::Vector3d(s.size()),
                          "rotation"_a = Eigen::Matrix3d(s.rotation()));
        } else if constexpr (std::is_same_v<T, collision::Sphere>) {
          return py::dict("type"_a = "sphere", "center"_a = Eigen::Vector3d(s.center()), "radius"_a = s.radius());
        } else if constexpr (std::is_same_v<T, collision::Cylinder>) {
          return py::dict("type"_a = "cylinder", "center"_a = Eigen::Vector3d(s.center()), "radius"_a = s.radius(),
                          "length"_a = s.length(), "rotation"_a = Eigen::Matrix3d(s.rotation()));
        } else {
          Eigen::MatrixXd v(static_cast<Eigen::Index>(s.vertices().size()), 3);
          for (std::size_t i = 0; i < s.vertices().size(); ++i) v.row(static_cast<Eigen::Index>(i)) = s.vertices()[i].transpose();
          Eigen::MatrixXi t(static_cast<Eigen::Index>(s.triangles().size()), 3);
          for (std::size_t i = 0; i < s.triangles().size(); ++i)
            for (int k = 0; k < 3; ++k) t(static_cast<Eigen::Index>(i), k) = s.triangles()[i][static_cast<std::size_t>(k)];
          return py::dict("type"_a = "mesh", "vertices"_a = v, "triangles"_a = t);
        }
      },
      shape);
}

/// A planar shape from a Python description: a dict as in the scenario format, or a Robot with a
/// single rigid body.
Shape2D shape2_from(py::handle obj, const char* where) {
  if (py::isinstance<Robot>(obj)) {
    const auto& r = obj.cast<const Robot&>();
    if (r.robot.index() != 0 || std::get<Robot2D>(r.robot).body_count() != 1)
      check::fail(where, "a body must be a single planar shape (Robot.circle, Robot.box or Robot.polygon)");
    return std::get<Robot2D>(r.robot).body(0).shape();
  }
  if (!py::isinstance<py::dict>(obj)) throw py::type_error(std::string(where) + ": a body must be a Robot or a shape dict");
  const auto d = obj.cast<py::dict>();
  const std::string type = d["type"].cast<std::string>();
  const auto center = d.contains("center") ? d["center"].cast<Eigen::Vector2d>() : Eigen::Vector2d::Zero().eval();
  if (type == "circle") return collision::Circle(center, d["radius"].cast<double>());
  if (type == "box")
    return collision::OrientedBox(center, d["size"].cast<Eigen::Vector2d>(), d.contains("angle") ? d["angle"].cast<double>() : 0.0);
  if (type == "polygon") return collision::Polygon(points2(d["vertices"].cast<Eigen::MatrixXd>(), where, "vertices"));
  check::fail(where, "unknown shape type '" + type + "' (circle, box, polygon)");
}

Footprint footprint_of(const Shape2D& shape) {
  return std::visit([](const auto& s) { return Footprint(s); }, shape);
}

std::vector<Footprint> footprints(const py::iterable& items, const char* where) {
  std::vector<Footprint> out;
  for (py::handle item : items) out.push_back(footprint_of(shape2_from(item, where)));
  return out;
}

// ---- goals --------------------------------------------------------------------------------------

Goal make_goal(const Eigen::VectorXd& center, const std::optional<double>& radius,
               const std::optional<Eigen::VectorXd>& tolerance, const Topology& topology) {
  if (radius.has_value() == tolerance.has_value())
    check::fail("Goal", "give exactly one of radius (a metric ball) or tolerance (a per-coordinate box)");
  if (radius) return Goal::ball(center, *radius, topology);
  return Goal::box(center, *tolerance, topology);
}

/// A goal given as a Goal or as {"center": ..., "radius": r} / {"center": ..., "tolerance": [...]},
/// in the topology of `system` (so that angles compare on the circle).
Goal goal_from(py::handle obj, const Topology& topology, const char* where) {
  if (py::isinstance<Goal>(obj)) {
    const auto& g = obj.cast<const Goal&>();
    return make_goal(g.center(), g.radius(), g.tolerance(), topology);
  }
  if (!py::isinstance<py::dict>(obj))
    throw py::type_error(std::string(where) + ": goal must be a kinoplan.Goal or a dict {\"center\": ..., \"radius\" or \"tolerance\": ...}");
  const auto d = obj.cast<py::dict>();
  for (auto item : d) {
    const std::string key = py::str(item.first);
    if (key != "center" && key != "radius" && key != "tolerance")
      check::fail(where, "goal has an unknown field '" + key + "' (center, radius, tolerance)");
  }
  if (!d.contains("center")) check::fail(where, "goal needs a center");
  std::optional<double> radius;
  std::optional<Eigen::VectorXd> tolerance;
  if (d.contains("radius") && !d["radius"].is_none()) radius = d["radius"].cast<double>();
  if (d.contains("tolerance") && !d["tolerance"].is_none()) tolerance = d["tolerance"].cast<Eigen::VectorXd>();
  return make_goal(d["center"].cast<Eigen::VectorXd>(), radius, tolerance, topology);
}

// ---- validity checkers --------------------------------------------------------------------------

Checker make_checker(const ScenarioSystem& system, const ScenarioWorld& world, const ScenarioRobot& robot,
                     double tolerance, std::optional<collision::StateBounds> bounds, const py::object& constraints) {
  std::vector<std::function<double(const Eigen::VectorXd&)>> hs;
  if (!constraints.is_none()) {
    std::size_t k = 0;
    for (py::handle h : constraints) {
      if (!PyCallable_Check(h.ptr()))
        throw py::type_error("ValidityChecker: phase_constraints[" + std::to_string(k) + "] must be callable h(x) -> float");
      py::object fn = py::reinterpret_borrow<py::object>(h);
      hs.emplace_back([fn](const Eigen::VectorXd& x) {
        py::gil_scoped_acquire gil;
        return fn(x).cast<double>();
      });
      ++k;
    }
  }
  Checker out;
  out.python_constraints = !hs.empty();
  out.keep_alive = std::visit([](const auto& w) { return std::shared_ptr<const void>(w); }, world);
  io::visit_checker(
      system, world, robot, tolerance, std::move(bounds), std::move(hs),
      [&](const auto& sys, const auto& checker) {
        using C = std::decay_t<decltype(checker)>;
        using State = typename C::State;
        auto c = std::make_shared<C>(checker);
        const int n = sys.state_dim();
        out.state_dim = n;
        out.typed = c;
        out.typed_type = typeid(C);
        auto state = [n](const Eigen::VectorXd& x, const char* where, const char* name) {
          return to_vector<State>(x, n, where, name);
        };
        out.is_valid = [c, state](const Eigen::VectorXd& x) { return c->is_valid(state(x, "is_valid", "x")); };
        out.satisfies_constraints = [c, state](const Eigen::VectorXd& x) {
          return c->satisfies_constraints(state(x, "satisfies_constraints", "x"));
        };
        out.clearance = [c, state](const Eigen::VectorXd& x) { return c->clearance(state(x, "clearance", "x")); };
        out.segment_valid = [c, state](const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
          return c->segment_valid(state(a, "segment_valid", "x0"), state(b, "segment_valid", "x1"));
        };
        const Topology topology(sys.topology());
        out.trajectory_valid = [c, n, topology](const Eigen::VectorXd& t, const Eigen::MatrixXd& x) {
          if (x.rows() != t.size())
            check::fail("trajectory_valid", "trajectory has " + std::to_string(t.size()) + " times but " +
                                                std::to_string(x.rows()) + " states");
          if (x.rows() > 0 && x.cols() != n)
            check::fail("trajectory_valid", "trajectory states have dimension " + std::to_string(x.cols()) +
                                                ", expected " + std::to_string(n));
          StateTrajectory<Eigen::Dynamic, Eigen::Dynamic> trajectory(topology);
          for (Eigen::Index k = 0; k < x.rows(); ++k)
            trajectory.push_back(t(k), x.row(k).transpose(), Eigen::VectorXd());
          return c->trajectory_valid(trajectory);
        };
        return 0;
      },
      "ValidityChecker");
  return out;
}

std::optional<collision::StateBounds> bounds_from(const py::object& bounds, const char* where) {
  if (bounds.is_none()) return std::nullopt;
  if (py::isinstance<py::dict>(bounds)) {
    const auto d = bounds.cast<py::dict>();
    if (!d.contains("lower") || !d.contains("upper")) check::fail(where, "bounds dict needs 'lower' and 'upper'");
    return collision::StateBounds{d["lower"].cast<Eigen::VectorXd>(), d["upper"].cast<Eigen::VectorXd>()};
  }
  const auto pair = bounds.cast<py::sequence>();
  if (pair.size() != 2) check::fail(where, "bounds must be (lower, upper) or {'lower': ..., 'upper': ...}");
  return collision::StateBounds{pair[0].cast<Eigen::VectorXd>(), pair[1].cast<Eigen::VectorXd>()};
}

ScenarioWorld world_from(py::handle obj, const char* where) {
  if (py::isinstance<World2D>(obj)) return obj.cast<std::shared_ptr<World2D>>();
  if (py::isinstance<World3D>(obj)) return obj.cast<std::shared_ptr<World3D>>();
  throw py::type_error(std::string(where) + ": world must be a kinoplan.World2D or kinoplan.World3D");
}

py::object world_to_python(const ScenarioWorld& world) {
  return std::visit([](const auto& w) { return py::cast(w); }, world);
}

ScenarioRobot default_robot_for(const ScenarioSystem& system) {
  return std::visit(
      [](const auto& s) -> ScenarioRobot {
        using S = std::decay_t<decltype(s)>;
        if constexpr (std::is_same_v<S, systems::RigidBody3D>) {
          return collision::default_body(s);
        } else if constexpr (std::is_same_v<S, systems::IntegratorChain<>>) {
          check::fail("Robot.default", "Integrators has no natural shape: use Robot.circle(r) or Robot.polygon(...)");
        } else {
          return collision::default_robot(s);
        }
      },
      system);
}

constexpr const char* checker_doc = R"doc(
The validity test of X_free (Formulation 14.1, Section 14.1.3): state bounds, phase constraints
h_i(x) <= 0, and the robot's bodies placed at kappa(x) free of the world's obstacles.

Segments between states are checked by bisection with a clearance certificate: a segment reported
valid has no configuration at which any point of the robot lies deeper than tolerance / 2 inside an
obstacle; a segment reported invalid has a colliding configuration (no false alarms). Bounds and
phase constraints are checked at the given states only.

Args:
    world: a World2D (planar systems) or World3D (RigidBody3D).
    system: one of the systems of kinoplan.systems that scenarios accept.
    robot: a Robot; None gives the system's default robot.
    phase_constraints: callables h(x) -> float, allowed where h(x) <= 0.
    tolerance: segment checking tolerance, a length in the workspace.
    bounds: (lower, upper) or {"lower": ..., "upper": ...}; None for no bounds.)doc";

}  // namespace

void bind_collision(py::module_& m) {
  // ---- World2D -------------------------------------------------------------------------------
  py::class_<World2D, std::shared_ptr<World2D>> w2(m, "World2D", R"doc(
A planar world W = R^2 of obstacles: polygons (convex or not), circles and oriented boxes, checked
by FCL with a dynamic AABB tree broad phase.)doc");
  w2.def(py::init<>())
      .def("add_polygon", [](World2D& w, const Eigen::MatrixXd& v) { return w.add_polygon(points2(v, "World2D.add_polygon", "vertices")); },
           "vertices"_a, "Adds a simple polygon (either orientation, convex or not); returns its index.")
      .def("add_circle", [](World2D& w, const Eigen::Vector2d& c, double r) { return w.add_circle(c, r); }, "center"_a,
           "radius"_a, "Adds a disc; returns its index.")
      .def("add_box", [](World2D& w, const Eigen::Vector2d& c, const Eigen::Vector2d& size, double angle) {
             return w.add_box(c, size, angle); }, "center"_a, "size"_a, "angle"_a = 0.0,
           "Adds a rectangle of full extents size, rotated by angle about its centre; returns its index.")
      .def_property_readonly("obstacles", [](const World2D& w) {
             py::list out;
             for (const auto& s : w.obstacles()) out.append(shape2_dict(s));
             return out; }, "The obstacles as dicts {'type': 'circle' | 'box' | 'polygon', ...}.")
      .def("__len__", &World2D::size)
      .def("__repr__", [](const World2D& w) { return "World2D(" + std::to_string(w.size()) + " obstacles)"; });

  // ---- World3D -------------------------------------------------------------------------------
  py::class_<World3D, std::shared_ptr<World3D>> w3(m, "World3D", R"doc(
A spatial world W = R^3 of boxes, spheres, cylinders and triangle meshes (OBJ or STL files), checked
by FCL with a dynamic AABB tree broad phase.)doc");
  w3.def(py::init<>())
      .def("add_box", [](World3D& w, const Eigen::Vector3d& c, const Eigen::Vector3d& size, const py::object& rotation) {
             return w.add_box(c, size, rotation_from(rotation, "World3D.add_box")); }, "center"_a, "size"_a,
           "rotation"_a = py::none(),
           "Adds a box of full extents size; rotation is a 3 x 3 matrix or a quaternion (a, b, c, d).")
      .def("add_sphere", [](World3D& w, const Eigen::Vector3d& c, double r) { return w.add_sphere(c, r); }, "center"_a, "radius"_a)
      .def("add_cylinder", [](World3D& w, const Eigen::Vector3d& c, double r, double length, const py::object& rotation) {
             return w.add_cylinder(c, r, length, rotation_from(rotation, "World3D.add_cylinder")); },
           "center"_a, "radius"_a, "length"_a, "rotation"_a = py::none(),
           "Adds a cylinder centred at center, its axis the rotated z axis.")
      .def("add_mesh", [](World3D& w, const py::object& source, const py::object& triangles) {
             if (py::isinstance<py::str>(source) || py::hasattr(source, "__fspath__")) {
               if (!triangles.is_none()) check::fail("World3D.add_mesh", "give a path or vertices and triangles, not both");
               const std::string path = py::str(py::module_::import("os").attr("fspath")(source));
               return w.add_mesh(collision::TriangleMesh::load(path));
             }
             if (triangles.is_none()) check::fail("World3D.add_mesh", "triangles are required with vertices");
             const auto v = source.cast<Eigen::MatrixXd>();
             const auto t = triangles.cast<Eigen::MatrixXi>();
             if (v.cols() != 3 || t.cols() != 3) check::fail("World3D.add_mesh", "vertices and triangles must have 3 columns");
             std::vector<Eigen::Vector3d> vs;
             for (Eigen::Index i = 0; i < v.rows(); ++i) vs.emplace_back(v.row(i).transpose());
             std::vector<std::array<int, 3>> ts;
             for (Eigen::Index i = 0; i < t.rows(); ++i) ts.push_back({t(i, 0), t(i, 1), t(i, 2)});
             return w.add_mesh(collision::TriangleMesh(std::move(vs), std::move(ts))); },
           "path_or_vertices"_a, "triangles"_a = py::none(),
           "Adds a triangle mesh from an OBJ or STL file, or from vertices (n, 3) and triangles (m, 3).")
      .def_property_readonly("obstacles", [](const World3D& w) {
             py::list out;
             for (const auto& s : w.obstacles()) out.append(shape3_dict(s));
             return out; }, "The obstacles as dicts {'type': 'box' | 'sphere' | 'cylinder' | 'mesh', ...}.")
      .def("__len__", &World3D::size)
      .def("__repr__", [](const World3D& w) { return "World3D(" + std::to_string(w.size()) + " obstacles)"; });

  // ---- Robot ---------------------------------------------------------------------------------
  py::class_<Robot> robot(m, "Robot", R"doc(
The robot's geometry attached to the system's configuration: a rigid footprint (cars, drives), a
translating body (point masses), one body per trailer (TrailerCar), one per link (arms), or a rigid
body in space (RigidBody3D). Make one with the static constructors.)doc");
  robot
      .def_static("circle", [](double r) { return Robot{Robot2D::rigid(Footprint::circle(r))}; }, "radius"_a,
                  "A disc centred on the robot's origin.")
      .def_static("box", [](const Eigen::VectorXd& size) {
             if (size.size() == 2) return Robot{Robot2D::rigid(Footprint::box(size))};
             if (size.size() == 3) return Robot{Body3D::box(size)};
             check::fail("Robot.box", "size must have 2 (planar) or 3 (spatial) entries, got " + std::to_string(size.size())); },
           "size"_a, "A rectangle (2 entries) or box (3 entries) centred on the robot's origin.")
      .def_static("polygon", [](const Eigen::MatrixXd& v) {
             return Robot{Robot2D::rigid(Footprint::polygon(points2(v, "Robot.polygon", "vertices")))}; },
           "vertices"_a, "A polygon in the robot frame (convex or not).")
      .def_static("sphere", [](double r) { return Robot{Body3D::sphere(r)}; }, "radius"_a, "A sphere (spatial robots).")
      .def_static("translating", [](const py::object& body) {
             return Robot{Robot2D::translating(footprint_of(shape2_from(body, "Robot.translating")))}; }, "body"_a,
           "A body that translates without turning: configuration (x, y) (point masses).")
      .def_static("trailer_chain", [](const py::object& car, const py::iterable& trailers, const std::vector<double>& hitches) {
             return Robot{Robot2D::trailer_chain(footprint_of(shape2_from(car, "Robot.trailer_chain")),
                                                 footprints(trailers, "Robot.trailer_chain"), hitches)}; },
           "car"_a, "trailers"_a, "hitch_lengths"_a,
           "A car body and one body per trailer, each in its own axle frame (13.19).")
      .def_static("planar_arm", [](const py::iterable& links, const std::vector<double>& lengths, const Eigen::Vector2d& base,
                                   double base_angle) {
             return Robot{Robot2D::planar_arm(footprints(links, "Robot.planar_arm"), lengths, base, base_angle)}; },
           "links"_a, "link_lengths"_a, "base"_a = Eigen::Vector2d::Zero().eval(), "base_angle"_a = 0.0,
           "One body per link, each in its joint frame (x along the link); relative joint angles.")
      .def_static("default", [](const py::object& system) { return Robot{default_robot_for(to_scenario_system(system, "Robot.default"))}; },
                  "system"_a, "The system's natural shape (see docs/scenarios.md).")
      .def_property_readonly("dimension", [](const Robot& r) { return r.robot.index() == 0 ? 2 : 3; })
      .def_property_readonly("linkage", [](const Robot& r) -> std::string {
             if (r.robot.index() == 1) return "rigid_3d";
             switch (std::get<Robot2D>(r.robot).linkage()) {
               case collision::Linkage::rigid: return "rigid";
               case collision::Linkage::translating: return "translating";
               case collision::Linkage::trailer_chain: return "trailer_chain";
               case collision::Linkage::planar_arm: return "planar_arm";
             }
             return "?"; }, "'rigid', 'translating', 'trailer_chain', 'planar_arm' or 'rigid_3d'.")
      .def_property_readonly("bodies", [](const Robot& r) {
             py::list out;
             if (const auto* b = std::get_if<Body3D>(&r.robot)) {
               for (const auto& p : b->parts()) out.append(shape3_dict(p));
             } else {
               for (const auto& f : std::get<Robot2D>(r.robot).bodies()) out.append(shape2_dict(f.shape()));
             }
             return out; }, "The shapes of the bodies (planar) or of the parts of the body (spatial), in their own frames.")
      .def("poses", [](const Robot& r, const Eigen::VectorXd& q) {
             const auto* planar = std::get_if<Robot2D>(&r.robot);
             if (!planar) check::fail("Robot.poses", "only planar robots have body poses (x, y, theta)");
             if (q.size() < planar->configuration_dim())
               check::fail("Robot.poses", "q needs at least " + std::to_string(planar->configuration_dim()) + " coordinates");
             check::finite(q, "Robot.poses", "q");
             collision::Pose2DList poses;
             planar->poses(q, poses);
             const auto bodies = static_cast<Eigen::Index>(planar->body_count());
             Eigen::MatrixXd out(bodies, 3);
             for (Eigen::Index i = 0; i < bodies; ++i) out.row(i) = poses[static_cast<std::size_t>(i)].transpose();
             return out; }, "q"_a, "The pose (x, y, theta) of every body at configuration q, shape (bodies, 3).")
      .def("__repr__", [](const Robot& r) {
             if (r.robot.index() == 1) return std::string("Robot(rigid_3d, ") + std::to_string(std::get<Body3D>(r.robot).parts().size()) + " parts)";
             return "Robot(" + std::to_string(std::get<Robot2D>(r.robot).body_count()) + " planar bodies)"; });

  // ---- Goal ----------------------------------------------------------------------------------
  py::class_<Goal> goal(m, "Goal", R"doc(
A goal region X_G: a metric ball (radius) in the system's metric, or a per-coordinate box
(tolerance; infinite entries leave a coordinate free). Angles compare on the circle when the goal
knows them: from `system`, from `angles` (a mask), or when a Scenario adopts the goal.)doc");
  goal.def(py::init([](const Eigen::VectorXd& center, std::optional<double> radius, std::optional<Eigen::VectorXd> tolerance,
                       const py::object& system, std::optional<std::vector<bool>> angles) {
             Topology topology(static_cast<int>(center.size()));
             if (!system.is_none() && angles)
               check::fail("Goal", "give system or angles, not both (the system's topology says which coordinates are angles)");
             if (!system.is_none()) {
               topology = topology_of(to_scenario_system(system, "Goal"));
             } else if (angles) {
               if (static_cast<Eigen::Index>(angles->size()) != center.size())
                 check::fail("Goal", "angles must have one entry per coordinate of center");
               for (std::size_t i = 0; i < angles->size(); ++i)
                 if ((*angles)[i]) topology.set_angle(static_cast<int>(i));
             }
             return make_goal(center, radius, tolerance, topology); }),
           "center"_a, "radius"_a = py::none(), "tolerance"_a = py::none(), "system"_a = py::none(), "angles"_a = py::none())
      .def("contains", [](const Goal& g, const Eigen::VectorXd& x) { return g.contains(x); }, "x"_a, "Whether x lies in X_G.")
      .def("distance", [](const Goal& g, const Eigen::VectorXd& x) { return g.distance(x); }, "x"_a,
           "0 inside; outside, the metric distance beyond the ball, or the largest excess over the tolerance (box).")
      .def_property_readonly("center", [](const Goal& g) { return Eigen::VectorXd(g.center()); })
      .def_property_readonly("radius", &Goal::radius)
      .def_property_readonly("tolerance", [](const Goal& g) { return g.tolerance(); })
      .def("to_dict", [](const Goal& g) {
             py::dict d("center"_a = Eigen::VectorXd(g.center()));
             if (g.radius()) d["radius"] = *g.radius(); else d["tolerance"] = *g.tolerance();
             return d; })
      .def("__repr__", [](const Goal& g) { return std::string(g.radius() ? "Goal(ball)" : "Goal(box)"); });

  // ---- ValidityChecker -------------------------------------------------------------------------
  py::class_<collision::TrajectoryValidity>(m, "TrajectoryValidity", "Result of trajectory_valid; truthy when valid.")
      .def_readonly("valid", &collision::TrajectoryValidity::valid)
      .def_readonly("first_invalid_time", &collision::TrajectoryValidity::first_invalid_time,
                    "Earliest time found invalid (NaN when valid).")
      .def("__bool__", [](const collision::TrajectoryValidity& v) { return v.valid; })
      .def("__repr__", [](const collision::TrajectoryValidity& v) {
        return v.valid ? std::string("TrajectoryValidity(valid)") : "TrajectoryValidity(invalid at t=" + check::format_number(v.first_invalid_time) + ")"; });

  py::class_<Checker> checker(m, "ValidityChecker", checker_doc);
  checker.def(py::init([](const py::object& world, const py::object& system, const py::object& robot,
                          const py::object& phase_constraints, double tolerance, const py::object& bounds) {
                const ScenarioSystem sys = to_scenario_system(system, "ValidityChecker");
                const ScenarioRobot r = robot.is_none() ? default_robot_for(sys) : robot.cast<const Robot&>().robot;
                return make_checker(sys, world_from(world, "ValidityChecker"), r, tolerance,
                                    bounds_from(bounds, "ValidityChecker"), phase_constraints); }),
              "world"_a, "system"_a, "robot"_a = py::none(), "phase_constraints"_a = py::none(), "tolerance"_a = 0.01,
              "bounds"_a = py::none())
      .def_readonly("state_dim", &Checker::state_dim)
      .def("is_valid", [](const Checker& c, const Eigen::VectorXd& x) { return c.is_valid(x); }, "x"_a,
           "In bounds, every h_i(x) <= 0, and collision-free.")
      .def("satisfies_constraints", [](const Checker& c, const Eigen::VectorXd& x) { return c.satisfies_constraints(x); }, "x"_a,
           "Bounds and phase constraints only.")
      .def("clearance", [](const Checker& c, const Eigen::VectorXd& x) { return c.clearance(x); }, "x"_a,
           "Distance from the robot to the nearest obstacle: 0 in contact, inf in an empty world.")
      .def("is_valid_many", [](const Checker& c, const Eigen::MatrixXd& X) {
             if (X.cols() != c.state_dim)
               check::fail("is_valid_many", "X must have shape (N, " + std::to_string(c.state_dim) + ")");
             std::vector<bool> out(static_cast<std::size_t>(X.rows()));
             auto run = [&] {
               for (Eigen::Index i = 0; i < X.rows(); ++i) out[static_cast<std::size_t>(i)] = c.is_valid(X.row(i).transpose());
             };
             if (c.python_constraints) { run(); } else { py::gil_scoped_release release; run(); }
             py::array_t<bool> result(X.rows());
             auto r = result.mutable_unchecked<1>();
             for (Eigen::Index i = 0; i < X.rows(); ++i) r(i) = out[static_cast<std::size_t>(i)];
             return result; }, "X"_a, "is_valid for every row of X, shape (N, n) -> bool array (N,).")
      .def("clearance_many", [](const Checker& c, const Eigen::MatrixXd& X) {
             if (X.cols() != c.state_dim)
               check::fail("clearance_many", "X must have shape (N, " + std::to_string(c.state_dim) + ")");
             Eigen::VectorXd out(X.rows());
             py::gil_scoped_release release;
             for (Eigen::Index i = 0; i < X.rows(); ++i) out(i) = c.clearance(X.row(i).transpose());
             return out; }, "X"_a, "clearance for every row of X.")
      .def("segment_valid", [](const Checker& c, const Eigen::VectorXd& a, const Eigen::VectorXd& b) { return c.segment_valid(a, b); },
           "x0"_a, "x1"_a, "Both states valid and the configuration segment between them collision-free.")
      .def("trajectory_valid", [](const Checker& c, const py::object& trajectory) {
             const auto t = trajectory.attr("t").cast<Eigen::VectorXd>();
             const auto x = trajectory.attr("x").cast<Eigen::MatrixXd>();
             return c.trajectory_valid(t, x); }, "trajectory"_a,
           "Every sample and every segment between samples valid; a TrajectoryValidity (truthy when valid) "
           "with the first invalid time.");

  // ---- Scenario ------------------------------------------------------------------------------
  py::register_exception<io::ScenarioError>(m, "ScenarioError", PyExc_ValueError);
  py::class_<Scenario> scenario(m, "Scenario", R"doc(
A planning problem (Formulation 14.1): system, world, robot, start x_I, goal region X_G, state
bounds, an optional time limit and the segment checking tolerance. Load and save scenario files
(JSON, docs/scenarios.md) with Scenario.load / save.)doc");
  scenario
      .def(py::init([](const py::object& system, const py::object& world, const py::object& robot, const Eigen::VectorXd& start,
                       const py::object& goal, const py::object& bounds, const std::string& name, const std::string& description,
                       std::optional<double> time_limit, double collision_tolerance) {
             ScenarioSystem sys = to_scenario_system(system, "Scenario");
             ScenarioRobot r = io::fit_robot(sys, robot.is_none() ? default_robot_for(sys) : robot.cast<const Robot&>().robot);
             Goal g = goal_from(goal, topology_of(sys), "Scenario");
             auto b = bounds_from(bounds, "Scenario");
             if (!b) check::fail("Scenario", "bounds are required (planners sample inside them)");
             Scenario s{name, description, std::move(sys), world_from(world, "Scenario"), std::move(r), start, std::move(g),
                        std::move(*b), time_limit, collision_tolerance};
             s.validate(name.empty() ? "<Scenario>" : name);
             return s; }),
           "system"_a, "world"_a, "robot"_a, "start"_a, "goal"_a, "bounds"_a, "name"_a = "", "description"_a = "",
           "time_limit"_a = py::none(), "collision_tolerance"_a = 0.01)
      .def_static("load", [](const py::object& path) { return io::load_scenario(std::string(py::str(path))); }, "path"_a,
                  "Reads a scenario file; errors (ScenarioError, a ValueError) name the file, the field and the reason.")
      .def_static("from_json", [](const std::string& text, const std::string& source) { return io::parse_scenario(text, source); },
                  "text"_a, "source"_a = "<string>", "Parses scenario JSON text.")
      .def("save", [](const Scenario& s, const py::object& path) { io::save_scenario(s, std::string(py::str(path))); }, "path"_a,
           "Writes the scenario file (generated obstacles are written as the shapes they made).")
      .def("to_json", &io::scenario_to_json, "The scenario file's text.")
      .def_readonly("name", &Scenario::name)
      .def_readonly("description", &Scenario::description)
      .def_property_readonly("system", [](const Scenario& s) { return from_scenario_system(s.system); })
      .def_property_readonly("system_type", [](const Scenario& s) { return io::system_type_name(s.system); })
      .def_property_readonly("world", [](const Scenario& s) { return world_to_python(s.world); })
      .def_property_readonly("robot", [](const Scenario& s) { return Robot{s.robot}; })
      .def_property_readonly("start", [](const Scenario& s) { return Eigen::VectorXd(s.start); })
      .def_readonly("goal", &Scenario::goal)
      .def_property_readonly("bounds", [](const Scenario& s) { return py::make_tuple(s.bounds.lower, s.bounds.upper); },
                             "(lower, upper) state bounds.")
      .def_readonly("time_limit", &Scenario::time_limit)
      .def_readonly("collision_tolerance", &Scenario::collision_tolerance)
      .def_property_readonly("dimension", [](const Scenario& s) { return s.planar() ? 2 : 3; })
      .def("configuration", [](const Scenario& s, const Eigen::VectorXd& x) {
             return std::visit([&](const auto& sys) {
               using State = typename std::decay_t<decltype(sys)>::State;
               const State xs = to_vector<State>(x, sys.state_dim(), "Scenario.configuration", "x");
               check::finite(xs, "Scenario.configuration", "x");
               return Eigen::VectorXd(sys.configuration(xs));
             }, s.system); }, "x"_a, "kappa(x): the configuration the robot's bodies are placed from.")
      .def("checker", [](const Scenario& s, const py::object& phase_constraints) {
             return make_checker(s.system, s.world, s.robot, s.collision_tolerance, s.bounds, phase_constraints); },
           "phase_constraints"_a = py::none(), "The ValidityChecker of the scenario (its bounds and tolerance).")
      .def("__repr__", [](const Scenario& s) {
        return "Scenario('" + s.name + "', " + io::system_type_name(s.system) + ", " + std::to_string(s.planar() ? 2 : 3) + "-D)"; });

  m.def("builtin_scenario_directory", [] { return io::builtin_scenario_directory().string(); },
        "The C++ library's built-in scenario folder (the package ships its own copy).");
}

}  // namespace kinoplan::python
