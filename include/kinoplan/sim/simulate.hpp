#pragma once
/// \file simulate.hpp
/// The system simulator of Section 14.3.2 (Figure 14.9): from x(0) and an action trajectory u~,
/// produce the state trajectory x~ of (14.1), forward in time or backward by (14.20).

#include <Eigen/Core>
#include <string>
#include <string_view>

#include "kinoplan/core/concepts.hpp"
#include "kinoplan/core/errors.hpp"
#include "kinoplan/core/trajectory.hpp"
#include "kinoplan/sim/cvode.hpp"
#include "kinoplan/sim/exact_linear.hpp"
#include "kinoplan/sim/integrators.hpp"

namespace kinoplan {

/// The reverse-time system of (14.20): x' = -f(x, u). Integrating it forward from x(0) over dt
/// gives x(-dt) of the original system, because f is time-invariant.
template <System S>
class ReversedSystem {
public:
  using State = typename S::State;
  using Action = typename S::Action;
  explicit ReversedSystem(const S& system) : system_(system) {}
  State f(const State& x, const Action& u) const { return -system_.f(x, u); }
  decltype(auto) topology() const { return system_.topology(); }
  decltype(auto) action_set() const { return system_.action_set(); }
  decltype(auto) configuration(const State& x) const { return system_.configuration(x); }
  int state_dim() const { return system_.state_dim(); }
  int action_dim() const { return system_.action_dim(); }
  std::vector<std::string> state_names() const { return system_.state_names(); }
  std::vector<std::string> action_names() const { return system_.action_names(); }
  // Reverse time keeps linearity: x' = (-A) x + (-B) u.
  auto A() const requires LinearSystem<S> { return (-system_.A()).eval(); }
  auto B() const requires LinearSystem<S> { return (-system_.B()).eval(); }

private:
  const S& system_;
};

template <System S>
using TrajectoryOf = StateTrajectory<S::State::RowsAtCompileTime, S::Action::RowsAtCompileTime>;
template <System S>
using ActionTrajectoryOf = ActionTrajectory<S::Action::RowsAtCompileTime>;

/// Validates segment k of an action trajectory: dimension, finiteness, positive duration, u in U.
template <System S>
void validate_control(const S& sys, const typename S::Action& u, double duration, std::size_t k) {
  constexpr std::string_view where = "simulate";
  const std::string name = "controls[" + std::to_string(k) + "]";
  check::dimension(u.size(), sys.action_dim(), where, name + ".u");
  check::finite(u, where, name + ".u");
  check::positive(duration, where, name + ".duration");
  if (!sys.action_set().contains(u)) check::fail(where, name + ".u lies outside the action set U of the system");
}

/// Validates x0 and every action of u~ against the system: dimensions, finiteness, positive
/// durations and step, and every action inside U.
template <System S>
void validate_simulation_input(const S& sys, const typename S::State& x0,
                               const ActionTrajectoryOf<S>& actions, double internal_step) {
  constexpr std::string_view where = "simulate";
  check::dimension(x0.size(), sys.state_dim(), where, "x0");
  check::finite(x0, where, "x0");
  check::positive(internal_step, where, "step");
  std::size_t k = 0;
  for (const auto& segment : actions.segments()) validate_control(sys, segment.action, segment.duration, k++);
}

/// Simulates `sys` from x0 under the action trajectory (14.1) with `integrator`. Each segment of
/// duration d is split into ceil(d / internal_step) equal substeps, and the trajectory records the
/// state after every substep, with the action in force from each sample on.
///
/// With `reverse`, the system is integrated backward in time by (14.20): segment k of `actions`
/// is applied over [-(d_0 + ... + d_k), -(d_0 + ... + d_{k-1})], the trajectory's times run
/// 0, -dt, ..., and simulating forward from its final state with `actions.reversed()` returns
/// to x0.
template <System S, class Integrator>
TrajectoryOf<S> simulate(const S& sys, const typename S::State& x0, const ActionTrajectoryOf<S>& actions,
                         Integrator& integrator, double internal_step, bool reverse = false) {
  validate_simulation_input(sys, x0, actions, internal_step);
  std::size_t samples = 1;
  for (const auto& segment : actions.segments())
    samples += static_cast<std::size_t>(substeps_for(segment.duration, internal_step));
  TrajectoryOf<S> trajectory(sys.topology());
  trajectory.reserve(samples);

  typename S::State x = x0;
  sys.topology().normalize(x);
  const double direction = reverse ? -1.0 : 1.0;
  double elapsed = 0.0;
  auto run = [&](const auto& system) {
    for (const auto& segment : actions.segments()) {
      const int substeps = substeps_for(segment.duration, internal_step);
      const double h = segment.duration / substeps;
      const double segment_start = elapsed;
      trajectory.push_back(direction * elapsed, x, segment.action);
      x = integrator.integrate(system, x, segment.action, segment.duration, substeps,
                               [&](int k, const typename S::State& xk) {
                                 if (k < substeps)
                                   trajectory.push_back(direction * (segment_start + k * h), xk,
                                                        segment.action);
                               });
      elapsed = segment_start + segment.duration;
    }
  };
  if (reverse) {
    run(ReversedSystem<S>(sys));
  } else {
    run(sys);
  }
  // Both branches as S::Action: it may differ from the trajectory's Action type (bounded storage).
  const typename S::Action last_action = actions.empty() ? zero_vector<typename S::Action>(sys.action_dim())
                                                         : typename S::Action(actions.segments().back().action);
  trajectory.push_back(direction * elapsed, x, last_action);
  return trajectory;
}

/// Integrator names accepted by `simulate_named` (and by the Python `kp.simulate`).
enum class IntegratorKind { euler, rk4, rk45, cvode, exact };

inline IntegratorKind integrator_kind(std::string_view name) {
  if (name == "euler") return IntegratorKind::euler;
  if (name == "rk4") return IntegratorKind::rk4;
  if (name == "rk45") return IntegratorKind::rk45;
  if (name == "cvode") return IntegratorKind::cvode;
  if (name == "exact") return IntegratorKind::exact;
  check::fail("simulate", "integrator must be one of 'euler', 'rk4', 'rk45', 'cvode', 'exact', got '" +
                              std::string(name) + "'");
}

/// Runtime selection of the integrator by name: "euler" (14.16), "rk4" (14.18), "rk45"
/// (Dormand-Prince with rtol/atol), "cvode" (SUNDIALS BDF with rtol/atol) or "exact" (matrix
/// exponential; linear systems only).
template <System S>
TrajectoryOf<S> simulate_named(const S& sys, const typename S::State& x0,
                               const ActionTrajectoryOf<S>& actions, std::string_view integrator,
                               double internal_step, bool reverse = false, double rtol = 1e-8,
                               double atol = 1e-10) {
  check::positive(rtol, "simulate", "rtol");
  check::positive(atol, "simulate", "atol");
  switch (integrator_kind(integrator)) {
    case IntegratorKind::euler: {
      Euler method;
      return simulate(sys, x0, actions, method, internal_step, reverse);
    }
    case IntegratorKind::rk4: {
      RK4 method;
      return simulate(sys, x0, actions, method, internal_step, reverse);
    }
    case IntegratorKind::rk45: {
      RK45 method(rtol, atol);
      return simulate(sys, x0, actions, method, internal_step, reverse);
    }
    case IntegratorKind::cvode: {
      Cvode method(CvodeMethod::bdf, rtol, atol);
      return simulate(sys, x0, actions, method, internal_step, reverse);
    }
    case IntegratorKind::exact:
      if constexpr (LinearSystem<S>) {
        ExactLinear method;
        return simulate(sys, x0, actions, method, internal_step, reverse);
      } else {
        check::fail("simulate", "integrator 'exact' needs a linear system x' = Ax + Bu");
      }
  }
  check::fail("simulate", "unknown integrator");
}

}  // namespace kinoplan
