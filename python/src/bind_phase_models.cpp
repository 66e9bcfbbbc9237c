// Python bindings of the models of Section 13.1.3 (velocity_constraints.hpp) and Section 13.2
// (phase_space.hpp), and of the integrator combinator of Section 13.2.4 as add_integrators().
//
// add_integrators works on the bound systems through a type-erased, run-time-sized system
// (ErasedSystem: std::function over Eigen::VectorXd). Each evaluation of f allocates its vectors;
// that is acceptable on this Python-only path (C++ code uses AddIntegrators<S, K> directly, which
// never allocates for fixed-size S). The erasure also makes chaining possible: the result of
// add_integrators is again a system add_integrators accepts.
#include "bind_system.hpp"

#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <utility>
#include <variant>

namespace kinoplan::python {
namespace {

using check::format_number;
using namespace kinoplan::systems;

// ---------------------------------------------------------------------------------------------
// Type erasure for add_integrators
// ---------------------------------------------------------------------------------------------

/// Any System behind std::function, with State = Action = Eigen::VectorXd. Keeps the wrapped
/// system's topology, action set (box, value restrictions, U_d), names, kappa and Jacobians
/// (closed form where the wrapped system has them).
class ErasedSystem {
public:
  using State = Eigen::VectorXd;
  using Action = Eigen::VectorXd;
  using Configuration = Eigen::VectorXd;

  State f(const State& x, const Action& u) const { return f_(x, u); }
  Eigen::MatrixXd jacobian_x(const State& x, const Action& u) const { return jacobians_(x, u).first; }
  Eigen::MatrixXd jacobian_u(const State& x, const Action& u) const { return jacobians_(x, u).second; }
  Configuration configuration(const State& x) const { return configuration_(x); }
  const Topology& topology() const { return topology_; }
  const ActionSet<Eigen::Dynamic>& action_set() const { return actions_; }
  int state_dim() const { return n_; }
  int action_dim() const { return m_; }
  std::vector<std::string> state_names() const { return state_names_; }
  std::vector<std::string> action_names() const { return action_names_; }

  template <System S>
  static ErasedSystem of(const S& system) {
    auto s = std::make_shared<const S>(system);
    ErasedSystem e;
    e.n_ = s->state_dim();
    e.m_ = s->action_dim();
    e.f_ = [s](const State& x, const Action& u) -> State {
      return State(s->f(typename S::State(x), typename S::Action(u)));
    };
    e.jacobians_ = [s](const State& x, const Action& u) {
      const auto lin = jacobians(*s, typename S::State(x), typename S::Action(u));
      return std::make_pair(Eigen::MatrixXd(lin.A), Eigen::MatrixXd(lin.B));
    };
    e.configuration_ = [s](const State& x) -> Configuration {
      return Configuration(s->configuration(typename S::State(x)));
    };
    e.topology_ = s->topology();
    const auto& u = s->action_set();
    e.actions_ = ActionSet<Eigen::Dynamic>(Eigen::VectorXd(u.lower()), Eigen::VectorXd(u.upper()));
    for (int i = 0; i < e.m_; ++i)
      if (!u.values(i).empty()) e.actions_.restrict_values(i, u.values(i));
    if (!u.discrete().empty()) {
      std::vector<Eigen::VectorXd> discrete;
      for (const auto& d : u.discrete()) discrete.emplace_back(d);
      e.actions_.set_discrete(std::move(discrete), u.is_finite());
    }
    e.state_names_ = s->state_names();
    e.action_names_ = s->action_names();
    return e;
  }

private:
  std::function<State(const State&, const Action&)> f_;
  std::function<std::pair<Eigen::MatrixXd, Eigen::MatrixXd>(const State&, const Action&)> jacobians_;
  std::function<Configuration(const State&)> configuration_;
  Topology topology_;
  ActionSet<Eigen::Dynamic> actions_;
  int n_ = 0, m_ = 0;
  std::vector<std::string> state_names_, action_names_;
};

/// What add_integrators returns.
using IntegratedSystem = AddIntegrators<ErasedSystem>;

// ---------------------------------------------------------------------------------------------
// LinearSystem: stack-sized states up to n = 12, heap vectors beyond
// ---------------------------------------------------------------------------------------------

inline constexpr int linear_stack_bound = 12;
using SmallLinear = LinearModel<Eigen::Dynamic, Eigen::Dynamic, linear_stack_bound>;
using LargeLinear = LinearModel<>;

struct LinearSystemBinding {
  std::variant<SmallLinear, LargeLinear> model;
};

struct LinearAccess {
  template <class F>
  decltype(auto) operator()(const LinearSystemBinding& bound, F&& f) const {
    return std::visit([&](const auto& s) -> decltype(auto) { return f(s); }, bound.model);
  }
};

LinearSystemBinding make_linear(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, double u_max) {
  if (a.rows() <= linear_stack_bound) return {SmallLinear(a, b, u_max)};
  return {LargeLinear(a, b, u_max)};
}

// ---------------------------------------------------------------------------------------------
// add_integrators
// ---------------------------------------------------------------------------------------------

// The erased form of a bound system, or nothing when obj is not one of these types.
template <class... Types>
std::optional<ErasedSystem> erase_any_of(const py::handle& obj) {
  std::optional<ErasedSystem> out;
  ((!out && py::isinstance<Types>(obj) ? (out = ErasedSystem::of(obj.cast<const Types&>()), true) : false), ...);
  return out;
}

ErasedSystem erase_bound_system(const py::handle& obj) {
  std::optional<ErasedSystem> e =
      erase_any_of<Unicycle, Pendulum, SimpleCar, DifferentialDrive, TrailerCar, BoxPusher, Airplane, PlateBall,
                   CircleTrapped, NonholonomicIntegrator, BetterUnicycle, SecondOrderUnicycle, ContinuousSteeringCar,
                   SmoothSteeringCar, SmoothDifferentialDrive, SecondOrderCar, IntegratedSystem>(obj);
  if (e) return *e;
  if (py::isinstance<LinearSystemBinding>(obj))
    return LinearAccess{}(obj.cast<const LinearSystemBinding&>(), [](const auto& s) { return ErasedSystem::of(s); });
  throw py::type_error("add_integrators: system must be one of Unicycle, Pendulum, SimpleCar, DifferentialDrive, "
                       "TrailerCar, BoxPusher, Airplane, PlateBall, CircleTrapped, NonholonomicIntegrator, "
                       "BetterUnicycle, SecondOrderUnicycle, ContinuousSteeringCar, SmoothSteeringCar, "
                       "SmoothDifferentialDrive, SecondOrderCar, LinearSystem or a result of add_integrators; got " +
                       std::string(py::str(py::type::of(obj).attr("__name__"))));
}

// A str, an int, or a sequence of them -> list of items.
std::vector<py::object> as_list(const py::object& value) {
  std::vector<py::object> items;
  if (py::isinstance<py::str>(value) || !py::isinstance<py::sequence>(value)) {
    items.push_back(value);
  } else {
    for (const auto& item : value.cast<py::sequence>()) items.push_back(py::reinterpret_borrow<py::object>(item));
  }
  return items;
}

IntegratedSystem add_integrators(const py::object& system, const py::object& actions, const py::object& max_rates,
                                 const py::object& state_names, const py::object& action_names) {
  constexpr const char* where = "add_integrators";
  ErasedSystem inner = erase_bound_system(system);
  const std::vector<std::string> names = inner.action_names();
  const std::vector<py::object> chosen = as_list(actions);
  if (chosen.empty()) check::fail(where, "actions must name at least one action");
  std::vector<IntegratedAction> specs;
  for (std::size_t k = 0; k < chosen.size(); ++k) {
    const py::object& item = chosen[k];
    const std::string label = "actions[" + std::to_string(k) + "]";
    IntegratedAction spec;
    if (py::isinstance<py::str>(item)) {
      const auto name = item.cast<std::string>();
      const auto it = std::find(names.begin(), names.end(), name);
      if (it == names.end()) {
        std::string known;
        for (const auto& n : names) known += (known.empty() ? "" : ", ") + n;
        check::fail(where, label + " '" + name + "' is not an action of the system (" + known + ")");
      }
      spec.action = static_cast<int>(it - names.begin());
    } else if (py::isinstance<py::int_>(item) && !py::isinstance<py::bool_>(item)) {
      spec.action = item.cast<int>();  // range checked by AddIntegrators
    } else {
      throw py::type_error(std::string(where) + ": " + label + " must be an action name or index");
    }
    specs.push_back(spec);
  }
  auto per_integrator = [&](const py::object& value, const char* what, auto assign) {
    if (value.is_none()) return;
    const std::vector<py::object> values = as_list(value);
    if (values.size() == 1 && specs.size() > 1 && !py::isinstance<py::str>(values[0])) {
      for (auto& spec : specs) assign(spec, values[0]);
      return;
    }
    if (values.size() != specs.size())
      check::fail(where, std::string(what) + " has " + std::to_string(values.size()) + " entries, expected " +
                             std::to_string(specs.size()) + " (one per integrated action)");
    for (std::size_t k = 0; k < specs.size(); ++k) assign(specs[k], values[k]);
  };
  per_integrator(max_rates, "max_rates", [](IntegratedAction& s, const py::object& v) { s.max_rate = v.cast<double>(); });
  per_integrator(state_names, "state_names",
                 [](IntegratedAction& s, const py::object& v) { s.state_name = v.cast<std::string>(); });
  per_integrator(action_names, "action_names",
                 [](IntegratedAction& s, const py::object& v) { s.action_name = v.cast<std::string>(); });
  return IntegratedSystem(std::move(inner), specs);
}

// ---------------------------------------------------------------------------------------------

template <class S>
py::class_<S> bind_model(py::module_& m, const char* name, const char* doc) {
  py::class_<S> cls(m, name, doc);
  bind_system_interface(cls, DirectAccess{});
  return cls;
}

std::string matrix_shape(const Eigen::MatrixXd& a) {
  return std::to_string(a.rows()) + "x" + std::to_string(a.cols());
}

}  // namespace

void bind_phase_models(py::module_& m) {
  const double inf = std::numeric_limits<double>::infinity();

  // --- Section 13.1.3 ---------------------------------------------------------------------------
  bind_model<BoxPusher>(m, "BoxPusher", R"doc(
Stable pushing of a box (Section 13.1.3): the robot and box drive like a forward-only simple car
with an asymmetric steering interval. State (x, y, theta), action (u_s, u_psi),

    x' = u_s cos theta,  y' = u_s sin theta,  theta' = (u_s / L) tan u_psi,

U = [0, max_speed] x [a, b] with -pi/2 < a < 0 < b < pi/2: tightest turns of radius L / tan(b) to
the left and L / tan(|a|) to the right; no reverse.)doc")
      .def(py::init([](double a, double b, double wheelbase, double max_speed) {
             return BoxPusher({a, b, wheelbase, max_speed});
           }),
           py::arg("a"), py::arg("b"), py::arg("wheelbase") = 1.0, py::arg("max_speed") = 1.0)
      .def_property_readonly("min_left_radius", &BoxPusher::min_left_radius, "L / tan(b).")
      .def_property_readonly("min_right_radius", &BoxPusher::min_right_radius, "L / tan(|a|).")
      .def("__repr__", [](const BoxPusher& s) {
        const auto& p = s.parameters();
        return "BoxPusher(a=" + format_number(p.a) + ", b=" + format_number(p.b) + ", wheelbase=" +
               format_number(p.wheelbase) + ", max_speed=" + format_number(p.max_speed) + ")";
      });

  bind_model<Airplane>(m, "Airplane", R"doc(
The Dubins airplane (13.20), corrected to theta' = u_omega: state (x, y, z, theta), action
(u_z, u_omega),

    x' = V cos theta,  y' = V sin theta,  z' = u_z,  theta' = u_omega,

with the fixed forward speed V = speed, |u_z| <= max_climb_rate, |u_omega| <= max_yaw_rate. A
constant action traces a helix of radius V / |u_omega|.)doc")
      .def(py::init([](double max_climb_rate, double max_yaw_rate, double speed) {
             return Airplane({speed, max_climb_rate, max_yaw_rate});
           }),
           py::arg("max_climb_rate") = 1.0, py::arg("max_yaw_rate") = 1.0, py::arg("speed") = 1.0)
      .def("__repr__", [](const Airplane& s) {
        const auto& p = s.parameters();
        return "Airplane(max_climb_rate=" + format_number(p.max_climb_rate) + ", max_yaw_rate=" +
               format_number(p.max_yaw_rate) + ", speed=" + format_number(p.speed) + ")";
      });

  bind_model<PlateBall>(m, "PlateBall", R"doc(
A ball of radius rho rolling on a plane without slipping or spinning (13.21): state
(theta, phi, x, y, psi), action (u1, u2),

    theta' = -u2,  phi' = u1 / cos theta,  x' = -rho (u1 sin psi + u2 cos psi),
    y' = -rho (u1 cos psi - u2 sin psi),  psi' = -u1 tan theta.

(theta, phi): spherical coordinates of the contact point on the ball (theta a latitude, real,
chart valid for |theta| < pi/2 where f is finite); (x, y): contact point in the plane; psi: the
ball's orientation about the contact normal. phi and psi are angles. |u_i| <= max_rate.)doc")
      .def(py::init([](double radius, double max_rate) { return PlateBall({radius, max_rate}); }),
           py::arg("radius") = 1.0, py::arg("max_rate") = 1.0)
      .def("__repr__", [](const PlateBall& s) {
        return "PlateBall(radius=" + format_number(s.parameters().radius) + ", max_rate=" +
               format_number(s.parameters().max_rate) + ")";
      });

  bind_model<CircleTrapped>(m, "CircleTrapped", R"doc(
A configuration trapped on a circle (13.22): state (x, y), action u,

    x' = y u,  y' = -x u.

Trajectories stay on x^2 + y^2 = r^2; a constant u turns the polar angle by -u t. |u| <= max_rate
(may be infinite: the book's U = R).)doc")
      .def(py::init([](double max_rate) { return CircleTrapped({max_rate}); }), py::arg("max_rate") = 1.0)
      .def("__repr__", [](const CircleTrapped& s) {
        return "CircleTrapped(max_rate=" + format_number(s.parameters().max_rate) + ")";
      });

  // --- Section 13.2 -----------------------------------------------------------------------------
  py::class_<LinearSystemBinding> linear(m, "LinearSystem", R"doc(
A linear system x' = A x + B u (13.37) with X = R^n and the box |u_i| <= u_max (u_max may be
infinite: U = R^m). A must be n x n and B n x m (m >= 1), both finite. Closed-form Jacobians
(A, B); the "exact" integrator of kinoplan.simulate applies.)doc");
  linear.def(py::init([](const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, double u_max) {
               return make_linear(a, b, u_max);
             }),
             py::arg("A"), py::arg("B"), py::arg("u_max") = inf);
  bind_system_interface(linear, LinearAccess{});
  linear
      .def_property_readonly("A", [](const LinearSystemBinding& l) {
            return LinearAccess{}(l, [](const auto& s) { return Eigen::MatrixXd(s.A()); }); },
          "The matrix A of x' = Ax + Bu.")
      .def_property_readonly("B", [](const LinearSystemBinding& l) {
            return LinearAccess{}(l, [](const auto& s) { return Eigen::MatrixXd(s.B()); }); },
          "The matrix B of x' = Ax + Bu.")
      .def("__repr__", [](const LinearSystemBinding& l) {
        return LinearAccess{}(l, [](const auto& s) {
          return "LinearSystem(A: " + matrix_shape(s.A()) + ", B: " + matrix_shape(s.B()) + ")";
        });
      });

  bind_model<NonholonomicIntegrator>(m, "NonholonomicIntegrator", R"doc(
Brockett's nonholonomic integrator (13.43): state (x1, x2, x3), action (u1, u2),

    x1' = u1,  x2' = u2,  x3' = x1 u2 - x2 u1,

with |u_i| <= max_rate (may be infinite).)doc")
      .def(py::init([](double max_rate) { return NonholonomicIntegrator({max_rate}); }), py::arg("max_rate") = 1.0)
      .def("__repr__", [](const NonholonomicIntegrator& s) {
        return "NonholonomicIntegrator(max_rate=" + format_number(s.parameters().max_rate) + ")";
      });

  bind_model<BetterUnicycle>(m, "BetterUnicycle", R"doc(
The unicycle with an integrator in front of its speed (13.45): state (x, y, theta, s), action
(u_a, u_omega),

    x' = s cos theta,  y' = s sin theta,  theta' = u_omega,  s' = u_a.

|u_a| <= max_acceleration, |u_omega| <= max_turn_rate; |s| <= max_speed is a state bound (a
validity question, not enforced by f).)doc")
      .def(py::init([](double max_speed, double max_acceleration, double max_turn_rate) {
             return BetterUnicycle({max_speed, max_acceleration, max_turn_rate});
           }),
           py::arg("max_speed") = 1.0, py::arg("max_acceleration") = 1.0, py::arg("max_turn_rate") = 1.0)
      .def("__repr__", [](const BetterUnicycle& s) {
        const auto& p = s.parameters();
        return "BetterUnicycle(max_speed=" + format_number(p.max_speed) + ", max_acceleration=" +
               format_number(p.max_acceleration) + ", max_turn_rate=" + format_number(p.max_turn_rate) + ")";
      });

  bind_model<SecondOrderUnicycle>(m, "SecondOrderUnicycle", R"doc(
The second-order unicycle (13.46): state (x, y, theta, s, omega), action (u_a, u_alpha),

    x' = s cos theta,  y' = s sin theta,  theta' = omega,  s' = u_a,  omega' = u_alpha.

|s| <= max_speed and |omega| <= max_turn_rate are state bounds (validity).)doc")
      .def(py::init([](double max_speed, double max_turn_rate, double max_acceleration,
                       double max_angular_acceleration) {
             return SecondOrderUnicycle({max_speed, max_turn_rate, max_acceleration, max_angular_acceleration});
           }),
           py::arg("max_speed") = 1.0, py::arg("max_turn_rate") = 1.0, py::arg("max_acceleration") = 1.0,
           py::arg("max_angular_acceleration") = 1.0)
      .def("__repr__", [](const SecondOrderUnicycle& s) {
        const auto& p = s.parameters();
        return "SecondOrderUnicycle(max_speed=" + format_number(p.max_speed) + ", max_turn_rate=" +
               format_number(p.max_turn_rate) + ", max_acceleration=" + format_number(p.max_acceleration) +
               ", max_angular_acceleration=" + format_number(p.max_angular_acceleration) + ")";
      });

  bind_model<ContinuousSteeringCar>(m, "ContinuousSteeringCar", R"doc(
The continuous-steering car (13.47) at the fixed speed s = 1: state (x, y, theta, phi), the one
action u_omega,

    x' = cos theta,  y' = sin theta,  theta' = tan(phi) / L,  phi' = u_omega.

|phi| <= max_steer is a state bound (validity), |u_omega| <= max_steer_rate.)doc")
      .def(py::init([](double wheelbase, double max_steer, double max_steer_rate) {
             return ContinuousSteeringCar({wheelbase, max_steer, max_steer_rate});
           }),
           py::arg("wheelbase") = 1.0, py::arg("max_steer") = 0.6, py::arg("max_steer_rate") = 1.0)
      .def("__repr__", [](const ContinuousSteeringCar& s) {
        const auto& p = s.parameters();
        return "ContinuousSteeringCar(wheelbase=" + format_number(p.wheelbase) + ", max_steer=" +
               format_number(p.max_steer) + ", max_steer_rate=" + format_number(p.max_steer_rate) + ")";
      });

  bind_model<SmoothSteeringCar>(m, "SmoothSteeringCar", R"doc(
The car with C^1 steering (13.48) at s = 1: state (x, y, theta, phi, omega), the one action u_alpha,

    x' = cos theta,  y' = sin theta,  theta' = tan(phi) / L,  phi' = omega,  omega' = u_alpha.

|phi| <= max_steer and |omega| <= max_steer_rate are state bounds (validity);
|u_alpha| <= max_steer_acceleration.)doc")
      .def(py::init([](double wheelbase, double max_steer, double max_steer_rate, double max_steer_acceleration) {
             return SmoothSteeringCar({wheelbase, max_steer, max_steer_rate, max_steer_acceleration});
           }),
           py::arg("wheelbase") = 1.0, py::arg("max_steer") = 0.6, py::arg("max_steer_rate") = 1.0,
           py::arg("max_steer_acceleration") = 1.0)
      .def("__repr__", [](const SmoothSteeringCar& s) {
        const auto& p = s.parameters();
        return "SmoothSteeringCar(wheelbase=" + format_number(p.wheelbase) + ", max_steer=" +
               format_number(p.max_steer) + ", max_steer_rate=" + format_number(p.max_steer_rate) +
               ", max_steer_acceleration=" + format_number(p.max_steer_acceleration) + ")";
      });

  bind_model<SecondOrderCar>(m, "SecondOrderCar", R"doc(
The second-order car: the simple car (13.15) with integrators on speed and steering (Section
13.2.4), state (x, y, theta, s, phi), action (u_a, u_omega),

    x' = s cos theta,  y' = s sin theta,  theta' = (s / L) tan phi,  s' = u_a,  phi' = u_omega.

|s| <= max_speed and |phi| <= max_steer are state bounds (validity); |u_a| <= max_acceleration,
|u_omega| <= max_steer_rate.)doc")
      .def(py::init([](double wheelbase, double max_steer, double max_speed, double max_acceleration,
                       double max_steer_rate) {
             return SecondOrderCar({wheelbase, max_steer, max_speed, max_acceleration, max_steer_rate});
           }),
           py::arg("wheelbase") = 1.0, py::arg("max_steer") = 0.6, py::arg("max_speed") = 1.0,
           py::arg("max_acceleration") = 1.0, py::arg("max_steer_rate") = 1.0)
      .def("__repr__", [](const SecondOrderCar& s) {
        const auto& p = s.parameters();
        return "SecondOrderCar(wheelbase=" + format_number(p.wheelbase) + ", max_steer=" + format_number(p.max_steer) +
               ", max_speed=" + format_number(p.max_speed) + ", max_acceleration=" +
               format_number(p.max_acceleration) + ", max_steer_rate=" + format_number(p.max_steer_rate) + ")";
      });

  bind_model<SmoothDifferentialDrive>(m, "SmoothDifferentialDrive", R"doc(
The second-order differential drive (13.49): state (x, y, theta, omega_l, omega_r), action
(u_l, u_r) the wheel accelerations,

    x' = (r/2)(omega_l + omega_r) cos theta,  y' = (r/2)(omega_l + omega_r) sin theta,
    theta' = (r/L)(omega_r - omega_l),  omega_l' = u_l,  omega_r' = u_r.

|omega_l|, |omega_r| <= max_wheel_speed are state bounds (validity);
|u_l|, |u_r| <= max_wheel_acceleration.)doc")
      .def(py::init([](double wheel_radius, double axle_length, double max_wheel_speed,
                       double max_wheel_acceleration) {
             return SmoothDifferentialDrive({wheel_radius, axle_length, max_wheel_speed, max_wheel_acceleration});
           }),
           py::arg("wheel_radius") = 1.0, py::arg("axle_length") = 1.0, py::arg("max_wheel_speed") = 1.0,
           py::arg("max_wheel_acceleration") = 1.0)
      .def("__repr__", [](const SmoothDifferentialDrive& s) {
        const auto& p = s.parameters();
        return "SmoothDifferentialDrive(wheel_radius=" + format_number(p.wheel_radius) + ", axle_length=" +
               format_number(p.axle_length) + ", max_wheel_speed=" + format_number(p.max_wheel_speed) +
               ", max_wheel_acceleration=" + format_number(p.max_wheel_acceleration) + ")";
      });

  // --- Section 13.2.4: add_integrators ------------------------------------------------------------
  bind_model<IntegratedSystem>(m, "IntegratedSystem", R"doc(
A system with integrators placed in front of some of its action variables (Section 13.2.4); made
by add_integrators(). State: the inner state followed by the integrated actions; action: the
inner action with each integrated u_i replaced by its derivative.)doc")
      .def_property_readonly("integrated_actions", &IntegratedSystem::integrated_actions,
                             "Indices of the inner actions that became states, in state order.")
      .def("__repr__", [](const IntegratedSystem& s) {
        std::string names;
        for (const auto& n : s.state_names()) names += (names.empty() ? "" : ", ") + n;
        return "IntegratedSystem(state=(" + names + "))";
      });

  m.def("add_integrators", &add_integrators, py::arg("system"), py::arg("actions"), py::arg("max_rates") = 1.0,
        py::arg("state_names") = py::none(), py::arg("action_names") = py::none(), R"doc(
Places an integrator in front of each chosen action variable of `system` (Section 13.2.4): the
action u_i becomes a new state coordinate (appended after the state, in the order given) and a new
action u_i' takes its place, with (u_i)' = u_i'.

Args:
    system: a kinoplan system (also a result of add_integrators, to chain integrators).
    actions: action names (e.g. "u_s") or indices, or a single one.
    max_rates: bound |u_i'| <= max_rate per new action (one number for all, or one per action).
    state_names, action_names: names of the new states / actions; default from the book:
        u_s -> (s, u_a), u_omega -> (omega, u_alpha), u_phi -> (phi, u_omega),
        u_l -> (omega_l, u_l), u_r -> (omega_r, u_r), otherwise u_X -> (X, u_X_dot).

The bounds of an integrated action become the bounds of its new state coordinate (a validity
question: f does not enforce them). Evaluations go through a type-erased wrapper (a little slower
than the named C++ models such as BetterUnicycle).

Raises:
    ValueError: unknown action name, index out of range, an action chosen twice, a bad max_rate.
    TypeError: a system of a type add_integrators does not know.)doc");
}

}  // namespace kinoplan::python
