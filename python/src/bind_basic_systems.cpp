// Python bindings of the unicycle (13.18) and the pendulum (13.65).
#include "bind_system.hpp"

#include <limits>

namespace kinoplan::python {

void bind_basic_systems(py::module_& m) {
  using systems::Pendulum;
  using systems::Unicycle;

  py::class_<Unicycle> unicycle(m, "Unicycle", R"doc(
The simple unicycle (13.18): state (x, y, theta), action (u_s, u_omega),

    x' = u_s cos theta,  y' = u_s sin theta,  theta' = u_omega,

with |u_s| <= max_speed and |u_omega| <= max_turn_rate.)doc");
  unicycle.def(py::init([](double max_speed, double max_turn_rate) {
                 return Unicycle({max_speed, max_turn_rate});
               }),
               py::arg("max_speed") = 1.0, py::arg("max_turn_rate") = 1.0);
  bind_system_interface(unicycle, DirectAccess{});
  unicycle.def("__repr__", [](const Unicycle& u) {
    return "Unicycle(max_speed=" + check::format_number(u.parameters().max_speed) +
           ", max_turn_rate=" + check::format_number(u.parameters().max_turn_rate) + ")";
  });

  py::class_<Pendulum> pendulum(m, "Pendulum", R"doc(
The pendulum with drag and thrust (13.65): state (theta, theta_dot), action u_f,

    theta'' = -(g / L) sin theta - (k / m) theta' + u_f / (m L),

theta measured from the downward vertical, wrapped to (-pi, pi]. |u_f| <= max_thrust.)doc");
  pendulum.def(py::init([](double length, double mass, double gravity, double drag, double max_thrust) {
                 return Pendulum({length, mass, gravity, drag, max_thrust});
               }),
               py::arg("length") = 1.0, py::arg("mass") = 1.0, py::arg("gravity") = 9.81,
               py::arg("drag") = 0.0, py::arg("max_thrust") = std::numeric_limits<double>::infinity());
  bind_system_interface(pendulum, DirectAccess{});
  pendulum.def("energy", [](const Pendulum& p, const Eigen::VectorXd& x) {
        const auto state = to_vector<Pendulum::State>(x, 2, "energy", "x");
        check::finite(state, "energy", "x");
        return p.energy(state);
      },
      py::arg("x"), "Mechanical energy m L^2 theta'^2 / 2 - m g L cos theta.");
  pendulum.def("__repr__", [](const Pendulum& p) {
    const auto& q = p.parameters();
    return "Pendulum(length=" + check::format_number(q.length) + ", mass=" + check::format_number(q.mass) +
           ", gravity=" + check::format_number(q.gravity) + ", drag=" + check::format_number(q.drag) + ")";
  });
}

}  // namespace kinoplan::python
