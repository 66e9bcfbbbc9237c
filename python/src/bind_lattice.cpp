// Python bindings of the motion-primitive sets of Section 14.2.3 (kinoplan.lattice.Primitives):
// generated with the Dubins curves as the BVP solver, saved and loaded as SBPL .mprim files.

#include <pybind11/numpy.h>

#include <optional>
#include <string>

#include <kinoplan/planners/primitives.hpp>

#include "bind_system.hpp"

namespace kinoplan::python {

namespace {

using planners::MotionPrimitive;
using planners::PrimitiveOptions;
using planners::PrimitiveSet;

Eigen::MatrixXd pose_matrix(const MotionPrimitive& p) {
  Eigen::MatrixXd out(static_cast<Eigen::Index>(p.poses.size()), 3);
  for (std::size_t i = 0; i < p.poses.size(); ++i) out.row(static_cast<Eigen::Index>(i)) = p.poses[i].transpose();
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
      .def_property_readonly("poses", &pose_matrix,
                             "(N, 3) poses (x, y, theta) relative to the start cell's centre, at most r / 2 apart")
      .def_readonly("curve", &MotionPrimitive::curve, "the CurvePath it follows from (0, 0, theta_k), or None")
      .def("__repr__", [](const MotionPrimitive& p) {
        return "MotionPrimitive(" + std::to_string(p.start_heading) + " -> " + std::to_string(p.end_heading) +
               ", offset=(" + std::to_string(p.offset.x()) + ", " + std::to_string(p.offset.y()) +
               "), length=" + check::format_number(p.length) + (p.reverse ? ", reverse" : "") + ")";
      });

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
