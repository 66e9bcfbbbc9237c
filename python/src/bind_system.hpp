#pragma once
// Shared binding code: every System gets the same Python surface (properties, f, _simulate).

#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <functional>
#include <memory>
#include <string>
#include <typeindex>
#include <utility>
#include <variant>

#include <kinoplan/kinoplan.hpp>

namespace kinoplan::python {

namespace py = pybind11;

/// Converts a NumPy vector to a system's fixed- or dynamic-size vector, checking its dimension.
template <class Vector>
Vector to_vector(const Eigen::VectorXd& value, Eigen::Index expected, const char* where, const char* name) {
  check::dimension(value.size(), expected, where, name);
  Vector out = zero_vector<Vector>(expected);
  for (Eigen::Index i = 0; i < expected; ++i) out(i) = value(i);
  return out;
}

/// Results of a simulation as NumPy-ready matrices: times (N,), states (N, n), actions (N, m).
struct SimulationArrays {
  Eigen::VectorXd t;
  Eigen::MatrixXd x;
  Eigen::MatrixXd u;
};

/// Rows of a matrix from a list of vectors of dimension `dim`.
template <class Vectors>
Eigen::MatrixXd rows_of(const Vectors& vectors, int dim) {
  Eigen::MatrixXd out(static_cast<Eigen::Index>(vectors.size()), dim);
  for (std::size_t k = 0; k < vectors.size(); ++k) out.row(static_cast<Eigen::Index>(k)) = vectors[k].transpose();
  return out;
}

/// A state trajectory as NumPy-ready arrays (states of dimension n, actions of dimension m).
template <class Trajectory>
SimulationArrays trajectory_arrays(const Trajectory& trajectory, int n, int m) {
  return {Eigen::Map<const Eigen::VectorXd>(trajectory.times().data(), static_cast<Eigen::Index>(trajectory.size())),
          rows_of(trajectory.states(), n), rows_of(trajectory.actions(), m)};
}

/// An action trajectory as (k, m) actions and (k,) durations.
template <class Controls>
void control_arrays(const Controls& controls, int m, Eigen::MatrixXd& actions, Eigen::VectorXd& durations) {
  const auto& segments = controls.segments();
  actions.resize(static_cast<Eigen::Index>(segments.size()), m);
  durations.resize(static_cast<Eigen::Index>(segments.size()));
  for (std::size_t k = 0; k < segments.size(); ++k) {
    actions.row(static_cast<Eigen::Index>(k)) = segments[k].action.transpose();
    durations(static_cast<Eigen::Index>(k)) = segments[k].duration;
  }
}

template <System S>
SimulationArrays simulate_arrays(const S& sys, const Eigen::VectorXd& x0, const Eigen::MatrixXd& controls,
                                 const Eigen::VectorXd& durations, const std::string& integrator, double step,
                                 bool reverse, double rtol, double atol) {
  using State = typename S::State;
  using Action = typename S::Action;
  const State x = to_vector<State>(x0, sys.state_dim(), "simulate", "x0");
  if (controls.rows() != durations.size())
    check::fail("simulate", "controls has " + std::to_string(controls.rows()) + " actions but " +
                                std::to_string(durations.size()) + " durations");
  if (controls.rows() > 0 && controls.cols() != sys.action_dim())
    check::fail("simulate", "controls[0].u has dimension " + std::to_string(controls.cols()) + ", expected " +
                                std::to_string(sys.action_dim()));
  ActionTrajectoryOf<S> actions;
  for (Eigen::Index k = 0; k < controls.rows(); ++k) {
    Action u = zero_vector<Action>(sys.action_dim());
    for (int i = 0; i < sys.action_dim(); ++i) u(i) = controls(k, i);
    // Checked here so that the message names controls[k] rather than ActionTrajectory::append.
    validate_control(sys, u, durations(k), static_cast<std::size_t>(k));
    actions.append(u, durations(k));
  }
  TrajectoryOf<S> trajectory;
  {
    py::gil_scoped_release release;
    trajectory = simulate_named(sys, x, actions, integrator, step, reverse, rtol, atol);
  }
  return trajectory_arrays(trajectory, sys.state_dim(), sys.action_dim());
}

/// x and u converted to the system's types, with their dimensions and finiteness checked; the
/// messages name `where` (the Python method) and the argument.
template <System S>
std::pair<typename S::State, typename S::Action> checked_point(const S& sys, const Eigen::VectorXd& x,
                                                               const Eigen::VectorXd& u, const char* where) {
  auto xs = to_vector<typename S::State>(x, sys.state_dim(), where, "x");
  auto us = to_vector<typename S::Action>(u, sys.action_dim(), where, "u");
  check::finite(xs, where, "x");
  check::finite(us, where, "u");
  return {std::move(xs), std::move(us)};
}

template <System S>
Eigen::VectorXd evaluate_f(const S& sys, const Eigen::VectorXd& x, const Eigen::VectorXd& u) {
  const auto [xs, us] = checked_point(sys, x, u, "f");
  return Eigen::VectorXd(sys.f(xs, us));
}

template <System S>
py::tuple evaluate_jacobians(const S& sys, const Eigen::VectorXd& x, const Eigen::VectorXd& u) {
  const auto [xs, us] = checked_point(sys, x, u, "jacobians");
  const auto lin = jacobians(sys, xs, us);
  return py::make_tuple(Eigen::MatrixXd(lin.A), Eigen::MatrixXd(lin.B));
}

inline constexpr const char* simulate_doc =
    "Internal: use kinoplan.simulate(system, x0, controls, ...). Returns (t, x, u) arrays.";

/// The Python surface shared by every system. `Access` maps the bound object to the System it
/// wraps (identity for plain systems, a visit for run-time-sized families).
template <class Bound, class Access>
void bind_system_interface(py::class_<Bound>& cls, Access access) {
  cls.def_property_readonly("state_dim", [access](const Bound& b) { return access(b, [](const auto& s) { return s.state_dim(); }); },
                            "Dimension n of the state x.")
      .def_property_readonly("action_dim", [access](const Bound& b) { return access(b, [](const auto& s) { return s.action_dim(); }); },
                             "Dimension m of the action u.")
      .def_property_readonly("state_names", [access](const Bound& b) { return access(b, [](const auto& s) { return s.state_names(); }); },
                             "Names of the state coordinates, in the book's symbols.")
      .def_property_readonly("action_names", [access](const Bound& b) { return access(b, [](const auto& s) { return s.action_names(); }); },
                             "Names of the action coordinates.")
      .def_property_readonly("action_lower", [access](const Bound& b) {
            return access(b, [](const auto& s) { return Eigen::VectorXd(s.action_set().lower()); }); },
                             "Lower bounds of the action set U.")
      .def_property_readonly("action_upper", [access](const Bound& b) {
            return access(b, [](const auto& s) { return Eigen::VectorXd(s.action_set().upper()); }); },
                             "Upper bounds of the action set U.")
      .def_property_readonly("angle_mask", [access](const Bound& b) {
            return access(b, [](const auto& s) {
              std::vector<bool> mask;
              for (int i = 0; i < s.topology().dim(); ++i) mask.push_back(s.topology().is_angle(i));
              return mask;
            }); },
                             "For each state coordinate, whether it is an angle on S^1 (wrapped to (-pi, pi]).")
      .def("f", [access](const Bound& b, const Eigen::VectorXd& x, const Eigen::VectorXd& u) {
            return access(b, [&](const auto& s) { return evaluate_f(s, x, u); }); },
           py::arg("x"), py::arg("u"), "The state transition equation x' = f(x, u).")
      .def("jacobians", [access](const Bound& b, const Eigen::VectorXd& x, const Eigen::VectorXd& u) {
            return access(b, [&](const auto& s) { return evaluate_jacobians(s, x, u); }); },
           py::arg("x"), py::arg("u"),
           "(A, B) = (df/dx, df/du) at (x, u): closed form where the model has it, central "
           "finite differences otherwise.")
      .def("_simulate", [access](const Bound& b, const Eigen::VectorXd& x0, const Eigen::MatrixXd& controls,
                                 const Eigen::VectorXd& durations, const std::string& integrator, double step,
                                 bool reverse, double rtol, double atol) {
            const SimulationArrays r = access(b, [&](const auto& s) {
              return simulate_arrays(s, x0, controls, durations, integrator, step, reverse, rtol, atol);
            });
            return py::make_tuple(r.t, r.x, r.u);
          },
           py::arg("x0"), py::arg("controls"), py::arg("durations"), py::arg("integrator"), py::arg("step"),
           py::arg("reverse"), py::arg("rtol"), py::arg("atol"), simulate_doc);
}

/// Access for a plain system: the bound object is the system.
struct DirectAccess {
  template <class S, class F>
  decltype(auto) operator()(const S& s, F&& f) const {
    return f(s);
  }
};

/// The Python `Integrators`: a chain of integrators of any order and dimension, fixed-size
/// where the variant has the sizes (bind_integrator_chains.cpp).
using AnyChain = std::variant<systems::IntegratorChain<1, 1>, systems::IntegratorChain<2, 1>, systems::IntegratorChain<3, 1>,
                              systems::IntegratorChain<1, 2>, systems::IntegratorChain<2, 2>, systems::IntegratorChain<3, 2>,
                              systems::IntegratorChain<1, 3>, systems::IntegratorChain<2, 3>, systems::IntegratorChain<3, 3>,
                              systems::IntegratorChain<>>;

// A named wrapper: pybind11 would otherwise treat the std::variant itself as a convertible value.
struct Integrators {
  AnyChain chain;
};

/// The Python `ValidityChecker` (bind_collision.cpp): a checker for any scenario system, its
/// concrete type erased behind std::function (the calls from Python cost far more than the
/// indirection). `typed` holds the concrete checker, of type `typed_type`, for C++ code that
/// can use it directly (the value iteration's inner loops).
struct Checker {
  int state_dim = 0;
  bool python_constraints = false;
  std::shared_ptr<const void> keep_alive;  // the world (the checker refers to it)
  std::shared_ptr<const void> typed;
  std::type_index typed_type = typeid(void);
  std::function<bool(const Eigen::VectorXd&)> is_valid;
  std::function<bool(const Eigen::VectorXd&)> satisfies_constraints;
  std::function<double(const Eigen::VectorXd&)> clearance;
  std::function<bool(const Eigen::VectorXd&, const Eigen::VectorXd&)> segment_valid;
  std::function<collision::TrajectoryValidity(const Eigen::VectorXd&, const Eigen::MatrixXd&)> trajectory_valid;
};

/// The Python `Robot` (bind_collision.cpp): planar bodies placed by the kinematics, or a rigid
/// body in space.
struct Robot {
  io::ScenarioRobot robot;
};

void bind_basic_systems(py::module_& systems);
void bind_integrator_chains(py::module_& systems);
void bind_newton_euler(py::module_& systems);
void bind_wheeled(py::module_& systems);
void bind_phase_models(py::module_& systems);
void bind_lagrangian_games(py::module_& systems, py::module_& games);
void bind_curves(py::module_& curves);
void bind_collision(py::module_& m);
void bind_planners(py::module_& m);
void bind_lattice(py::module_& lattice);
void bind_feedback(py::module_& feedback);

}  // namespace kinoplan::python
