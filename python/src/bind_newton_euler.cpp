// Python bindings of the Newton-Euler models of Section 13.3: LunarLander (Example 13.7),
// PlanarRigidBody (13.109), RigidBody3D (13.105 with (13.103) corrected; Implementation 16) and
// SkiddingCar (13.111)-(13.113).
#include "bind_system.hpp"

#include <limits>
#include <string>
#include <vector>

namespace kinoplan::python {
namespace {

using check::format_number;
using systems::ForceFrame;
using systems::LunarLander;
using systems::PlanarRigidBody;
using systems::RigidBody3D;
using systems::SkiddingCar;
using systems::Thruster;

// The state argument of energy() and friends, checked like f's.
template <class S>
typename S::State state_argument(const S& sys, const Eigen::VectorXd& x, const char* where) {
  const auto state = to_vector<typename S::State>(x, sys.state_dim(), where, "x");
  check::finite(state, where, "x");
  return state;
}

template <class S>
typename S::Action action_argument(const S& sys, const Eigen::VectorXd& u, const char* where) {
  const auto action = to_vector<typename S::Action>(u, sys.action_dim(), where, "u");
  check::finite(action, where, "u");
  return action;
}

// A 3-vector given as any sequence of 3 numbers (list, tuple, NumPy array).
Eigen::Vector3d vector3(py::handle value, const std::string& name) {
  Eigen::VectorXd v;
  try {
    v = value.cast<Eigen::VectorXd>();
  } catch (const py::cast_error&) {
    throw py::type_error("RigidBody3D: " + name + " must be a sequence of 3 numbers");
  }
  check::dimension(v.size(), 3, "RigidBody3D", name);
  return v;
}

double number(py::handle value, const std::string& name) {
  if (py::isinstance<py::bool_>(value) || !(py::isinstance<py::float_>(value) || py::isinstance<py::int_>(value) ||
                                            py::hasattr(value, "__float__")))
    throw py::type_error("RigidBody3D: " + name + " must be a number");
  return value.cast<double>();
}

// thrusters: a list of {"position": [3], "direction": [3], "max_force": float} dicts or of
// (position, direction, max_force) tuples.
std::vector<Thruster> parse_thrusters(const py::iterable& thrusters) {
  std::vector<Thruster> out;
  std::size_t k = 0;
  for (py::handle item : thrusters) {
    const std::string name = "thrusters[" + std::to_string(k++) + "]";
    Thruster t;
    if (py::isinstance<py::dict>(item)) {
      const auto entries = py::reinterpret_borrow<py::dict>(item);
      for (const auto& entry : entries) {
        const std::string key = py::str(entry.first);
        if (key != "position" && key != "direction" && key != "max_force")
          check::fail("RigidBody3D", name + " has the unknown key '" + key +
                                         "' (expected 'position', 'direction', 'max_force')");
      }
      for (const char* key : {"position", "direction", "max_force"})
        if (!entries.contains(key)) check::fail("RigidBody3D", name + " is missing '" + std::string(key) + "'");
      t.position = vector3(entries["position"], name + ".position");
      t.direction = vector3(entries["direction"], name + ".direction");
      t.max_force = number(entries["max_force"], name + ".max_force");
    } else if (py::isinstance<py::sequence>(item) && !py::isinstance<py::str>(item)) {
      const auto fields = py::reinterpret_borrow<py::sequence>(item);
      if (fields.size() != 3)
        check::fail("RigidBody3D", name + " must be (position, direction, max_force), got " +
                                       std::to_string(fields.size()) + " items");
      t.position = vector3(fields[0], name + ".position");
      t.direction = vector3(fields[1], name + ".direction");
      t.max_force = number(fields[2], name + ".max_force");
    } else {
      throw py::type_error("RigidBody3D: " + name +
                           " must be a dict {'position', 'direction', 'max_force'} or a (position, direction, "
                           "max_force) tuple");
    }
    out.push_back(t);
  }
  return out;
}

// inertia: a 3x3 matrix, or the 3 principal moments (a diagonal matrix).
Eigen::Matrix3d parse_inertia(const py::object& value) {
  const auto array = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(value);
  if (!array) throw py::type_error("RigidBody3D: inertia must be a 3x3 matrix or 3 principal moments");
  if (array.ndim() == 1 && array.shape(0) == 3)
    return Eigen::Vector3d(array.at(0), array.at(1), array.at(2)).asDiagonal();
  if (array.ndim() == 2 && array.shape(0) == 3 && array.shape(1) == 3) {
    Eigen::Matrix3d m;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) m(i, j) = array.at(i, j);
    return m;
  }
  std::string shape = "(";
  for (py::ssize_t i = 0; i < array.ndim(); ++i) shape += (i ? ", " : "") + std::to_string(array.shape(i));
  check::fail("RigidBody3D", "inertia must be a 3x3 matrix or 3 principal moments, got shape " + shape + ")");
}

ForceFrame force_frame(const std::string& name) {
  if (name == "world") return ForceFrame::world;
  if (name == "body") return ForceFrame::body;
  check::fail("PlanarRigidBody", "force_frame must be 'world' or 'body', got '" + name + "'");
}

}  // namespace

void bind_newton_euler(py::module_& m) {
  // ---- LunarLander ----
  py::class_<LunarLander> lander(m, "LunarLander", R"doc(
The lunar lander (Example 13.7): a particle in the plane with three binary thrusters.

State (q1, q2, q1_dot, q2_dot), q1 horizontal and q2 vertical (up); action (u_l, u_r, u_u) in
{0, 1}^3 (|U| = 8; any other action lies outside U):

    q1'' = (u_l f_left - u_r f_right) / mass,   q2'' = u_u f_up / mass - gravity     (13.58)-(13.59)

The left thruster pushes toward +q1, the right one toward -q1. (13.60) as printed has a stray
factor; (13.58)-(13.59) are implemented.)doc");
  lander.def(py::init([](double mass, double f_left, double f_right, double f_up, double gravity) {
               return LunarLander({mass, f_left, f_right, f_up, gravity});
             }),
             py::arg("mass"), py::arg("f_left"), py::arg("f_right"), py::arg("f_up"), py::arg("gravity") = 1.622);
  bind_system_interface(lander, DirectAccess{});
  lander.def_property_readonly("mass", [](const LunarLander& s) { return s.parameters().mass; })
      .def_property_readonly("f_left", [](const LunarLander& s) { return s.parameters().f_left; })
      .def_property_readonly("f_right", [](const LunarLander& s) { return s.parameters().f_right; })
      .def_property_readonly("f_up", [](const LunarLander& s) { return s.parameters().f_up; })
      .def_property_readonly("gravity", [](const LunarLander& s) { return s.parameters().gravity; })
      .def_property_readonly("discrete_actions", [](const LunarLander& s) {
            std::vector<Eigen::VectorXd> out;
            for (const auto& u : s.action_set().discrete()) out.emplace_back(u);
            return out;
          },
          "The 8 actions of the finite action set U.")
      .def("energy", [](const LunarLander& s, const Eigen::VectorXd& x) { return s.energy(state_argument(s, x, "energy")); },
           py::arg("x"), "Mechanical energy m (q1_dot^2 + q2_dot^2) / 2 + m g q2.")
      .def("__repr__", [](const LunarLander& s) {
        const auto& p = s.parameters();
        return "LunarLander(mass=" + format_number(p.mass) + ", f_left=" + format_number(p.f_left) +
               ", f_right=" + format_number(p.f_right) + ", f_up=" + format_number(p.f_up) +
               ", gravity=" + format_number(p.gravity) + ")";
      });

  // ---- PlanarRigidBody ----
  py::class_<PlanarRigidBody> planar(m, "PlanarRigidBody", R"doc(
The rigid body in the plane (13.109): state (p1, p2, theta, v1, v2, omega), action (F1, F2, N):

    p'' = F / mass,   theta'' = N / inertia,

F the force through the centre of mass and N the moment about it. force_frame "world": (F1, F2)
is the force in the inertial frame (as in (13.109)); "body": (F1, F2) is given in the body frame
and rotated by theta. Bounds |F1|, |F2| <= max_force, |N| <= max_torque (may be inf).)doc");
  planar.def(py::init([](double mass, double inertia, double max_force, double max_torque, const std::string& frame) {
               return PlanarRigidBody({mass, inertia, max_force, max_torque, force_frame(frame)});
             }),
             py::arg("mass"), py::arg("inertia"), py::arg("max_force") = 1.0, py::arg("max_torque") = 1.0,
             py::arg("force_frame") = "world");
  bind_system_interface(planar, DirectAccess{});
  planar.def_property_readonly("mass", [](const PlanarRigidBody& s) { return s.parameters().mass; })
      .def_property_readonly("inertia", [](const PlanarRigidBody& s) { return s.parameters().inertia; })
      .def_property_readonly("force_frame", [](const PlanarRigidBody& s) {
        return std::string(s.parameters().force_frame == ForceFrame::world ? "world" : "body");
      })
      .def("energy", [](const PlanarRigidBody& s, const Eigen::VectorXd& x) {
            return s.energy(state_argument(s, x, "energy"));
          },
          py::arg("x"), "Kinetic energy mass (v1^2 + v2^2) / 2 + inertia omega^2 / 2.")
      .def("__repr__", [](const PlanarRigidBody& s) {
        const auto& p = s.parameters();
        return "PlanarRigidBody(mass=" + format_number(p.mass) + ", inertia=" + format_number(p.inertia) +
               ", max_force=" + format_number(p.max_force) + ", max_torque=" + format_number(p.max_torque) +
               ", force_frame='" + (p.force_frame == ForceFrame::world ? "world" : "body") + "')";
      });

  // ---- RigidBody3D ----
  py::class_<RigidBody3D> body(m, "RigidBody3D", R"doc(
A free-floating 3-D rigid body driven by body-fixed thrusters (Section 13.3.3, Implementation 16).

State (13 coordinates) (p1, p2, p3, v1, v2, v3, a, b, c, d, omega1, omega2, omega3): centre of
mass and its velocity (inertial frame), unit quaternion h = (a, b, c, d) (scalar first; R(h) maps
body to inertial coordinates; renormalised by the integrators), body-frame angular velocity.
Action: one thrust u_i per thruster, in [0, max_force_i] ([-max_force_i, max_force_i] when
bidirectional).

    p' = v,  v' = R(h) sum_i u_i d_i / mass,  I omega' = sum_i r_i x (u_i d_i) - omega x (I omega),
    h' = h * (0, omega) / 2   ((13.103) corrected: a' = -(w1 b + w2 c + w3 d)/2, ...).

Args:
    mass: m > 0.
    inertia: the body-frame inertia matrix, 3x3 symmetric positive definite, or its 3 principal
        moments (a diagonal matrix).
    thrusters: up to 16 thrusters, each a dict {"position": [3], "direction": [3], "max_force": f}
        or a tuple (position, direction, max_force): body-frame point of application relative to
        the centre of mass, body-frame direction of the force (non-zero; normalised), bound f > 0.
    bidirectional: allow negative thrust.)doc");
  body.def(py::init([](double mass, const py::object& inertia, const py::iterable& thrusters, bool bidirectional) {
             return RigidBody3D(mass, parse_inertia(inertia), parse_thrusters(thrusters), bidirectional);
           }),
           py::arg("mass"), py::arg("inertia"), py::arg("thrusters") = py::list(), py::arg("bidirectional") = false);
  bind_system_interface(body, DirectAccess{});
  body.def_property_readonly("mass", [](const RigidBody3D& s) { return s.parameters().mass; })
      .def_property_readonly("inertia", [](const RigidBody3D& s) { return Eigen::Matrix3d(s.parameters().inertia); },
                             "The body-frame inertia matrix.")
      .def_property_readonly("thruster_count", &RigidBody3D::thruster_count)
      .def_property_readonly("bidirectional", [](const RigidBody3D& s) { return s.parameters().bidirectional; })
      .def("energy", [](const RigidBody3D& s, const Eigen::VectorXd& x) { return s.energy(state_argument(s, x, "energy")); },
           py::arg("x"), "Kinetic energy mass v.v / 2 + omega^T I omega / 2.")
      .def("angular_momentum_world", [](const RigidBody3D& s, const Eigen::VectorXd& x) {
            return Eigen::Vector3d(s.angular_momentum_world(state_argument(s, x, "angular_momentum_world")));
          },
          py::arg("x"), "Angular momentum about the centre of mass in the inertial frame, R(h) I omega.")
      .def("rotation", [](const RigidBody3D& s, const Eigen::VectorXd& x) {
            return Eigen::Matrix3d(RigidBody3D::rotation(state_argument(s, x, "rotation")));
          },
          py::arg("x"), "The rotation matrix R(h / |h|) of the state's quaternion (body to inertial frame).")
      .def("body_wrench", [](const RigidBody3D& s, const Eigen::VectorXd& u) {
            const auto [force, torque] = s.body_wrench(action_argument(s, u, "body_wrench"));
            return py::make_tuple(Eigen::Vector3d(force), Eigen::Vector3d(torque));
          },
          py::arg("u"), "(force, moment) of the thrusters in the body frame: (sum u_i d_i, sum r_i x u_i d_i).")
      .def("__repr__", [](const RigidBody3D& s) {
        return "RigidBody3D(mass=" + format_number(s.parameters().mass) +
               ", thrusters=" + std::to_string(s.thruster_count()) +
               (s.parameters().bidirectional ? ", bidirectional=True)" : ")");
      });

  // ---- SkiddingCar ----
  py::class_<SkiddingCar> car(m, "SkiddingCar", R"doc(
The car with tire skidding (13.111)-(13.113) at constant forward speed s.

State (x, y, theta, omega, v): centre of mass, heading, yaw rate, lateral (leftward) skid velocity;
action u_phi, the front steering angle (positive to the left), |u_phi| <= max_steering.

    x' = s cos theta - v sin theta,  y' = s sin theta + v cos theta,  theta' = omega,
    omega' = (a f_f - b f_r) / I,  v' = -s omega + (f_f + f_r) / m,
    f_f = c_f (u_phi - (v + a omega) / s),  f_r = c_r (b omega - v) / s.

The tire forces oppose the slip angles (the printed (13.112)-(13.113) have the opposite sign,
which makes straight driving unstable). Defaults: the book's automotive values m = 1460 kg,
c_f = 17000, c_r = 20000, a = 1.2 m, b = 1.5 m, I = 2170 kg m^2, s = 27 m/s.)doc");
  car.def(py::init([](double mass, double inertia, double c_f, double c_r, double a, double b, double speed,
                      double max_steering) {
            return SkiddingCar({mass, inertia, c_f, c_r, a, b, speed, max_steering});
          }),
          py::arg("mass") = 1460.0, py::arg("inertia") = 2170.0, py::arg("c_f") = 17000.0,
          py::arg("c_r") = 20000.0, py::arg("a") = 1.2, py::arg("b") = 1.5, py::arg("speed") = 27.0,
          py::arg("max_steering") = 0.5);
  bind_system_interface(car, DirectAccess{});
  car.def_property_readonly("speed", [](const SkiddingCar& s) { return s.parameters().speed; })
      .def("energy", [](const SkiddingCar& s, const Eigen::VectorXd& x) { return s.energy(state_argument(s, x, "energy")); },
           py::arg("x"), "Kinetic energy m (s^2 + v^2) / 2 + I omega^2 / 2.")
      .def("tire_forces", [](const SkiddingCar& s, const Eigen::VectorXd& x, const Eigen::VectorXd& u) {
            return Eigen::Vector2d(s.tire_forces(state_argument(s, x, "tire_forces"), action_argument(s, u, "tire_forces")));
          },
          py::arg("x"), py::arg("u"), "The lateral tire forces (f_f, f_r).")
      .def("__repr__", [](const SkiddingCar& s) {
        const auto& p = s.parameters();
        return "SkiddingCar(mass=" + format_number(p.mass) + ", inertia=" + format_number(p.inertia) +
               ", c_f=" + format_number(p.c_f) + ", c_r=" + format_number(p.c_r) + ", a=" + format_number(p.a) +
               ", b=" + format_number(p.b) + ", speed=" + format_number(p.speed) +
               ", max_steering=" + format_number(p.max_steering) + ")";
      });
}

}  // namespace kinoplan::python
