#pragma once
/// \file concepts.hpp
/// The compile-time interfaces that planners and simulators are templates over. Nothing here is
/// virtual: hot loops call these members directly.

#include <Eigen/Core>
#include <concepts>
#include <string>
#include <vector>

#include "kinoplan/core/action_set.hpp"
#include "kinoplan/core/topology.hpp"

namespace kinoplan {

/// A system x' = f(x, u) (Formulation 14.1, item 6).
///
/// - `State`, `Action`: Eigen column vectors, fixed-size where the dimension is known.
/// - `f(x, u)`: the state transition equation.
/// - `topology()`: the state space X in coordinates (angles wrap).
/// - `action_set()`: U as box bounds plus optional finite U_d (Section 14.2.2).
/// - `configuration(x)`: kappa : X -> C of Formulation 14.1, item 3.
/// - `state_dim()`, `action_dim()`, `state_names()`, `action_names()`.
template <class S>
concept System = requires(const S& sys, const typename S::State& x, const typename S::Action& u) {
  typename S::State;
  typename S::Action;
  { sys.f(x, u) } -> std::convertible_to<typename S::State>;
  { sys.topology() } -> std::convertible_to<const Topology&>;
  { sys.action_set() };
  { sys.configuration(x) };
  { sys.state_dim() } -> std::convertible_to<int>;
  { sys.action_dim() } -> std::convertible_to<int>;
  { sys.state_names() } -> std::convertible_to<std::vector<std::string>>;
  { sys.action_names() } -> std::convertible_to<std::vector<std::string>>;
};

/// A system that splits f into what depends on the action alone and the rest: `prepare(u)`
/// computes the former once (e.g. (u_s / L) tan u_phi of the simple car), and `f(x, prepared)`
/// equals `f(x, u)`. Integrators hold an action over many steps and use it when available.
template <class S>
concept PreparesActions = System<S> && requires(const S& sys, const typename S::State& x,
                                                const typename S::Action& u) {
  typename S::PreparedAction;
  { sys.prepare(u) } -> std::convertible_to<typename S::PreparedAction>;
  { sys.f(x, sys.prepare(u)) } -> std::convertible_to<typename S::State>;
};

/// The held action in the form f evaluates fastest: `sys.prepare(u)` where the system offers it,
/// u itself otherwise.
template <System S>
auto prepare_action(const S& sys, const typename S::Action& u) {
  if constexpr (PreparesActions<S>) {
    return sys.prepare(u);
  } else {
    return typename S::Action(u);
  }
}

/// A linear system x' = A x + B u (13.37); the "exact" integrator requires it.
template <class S>
concept LinearSystem = System<S> && requires(const S& sys) {
  { sys.A() };
  { sys.B() };
};

/// A validity checker: is a state in X_free (Formulation 14.1, item 4)?
template <class C, class State>
concept ValidityChecker = requires(const C& checker, const State& x) {
  { checker.is_valid(x) } -> std::convertible_to<bool>;
};

/// A metric on X: distance between two states, used for nearest neighbours and goal tests.
template <class M, class State>
concept Metric = requires(const M& metric, const State& a, const State& b) {
  { metric.distance(a, b) } -> std::convertible_to<double>;
};

/// The trivial validity checker: X_free = X.
struct AlwaysValid {
  template <class State>
  constexpr bool is_valid(const State&) const {
    return true;
  }
};

/// The weighted distance of the state space topology (short way round for angles).
class TopologyMetric {
public:
  explicit TopologyMetric(Topology topology) : topology_(std::move(topology)) {}
  template <class State>
  double distance(const State& a, const State& b) const {
    return topology_.distance(a, b);
  }
  const Topology& topology() const { return topology_; }

private:
  Topology topology_;
};

}  // namespace kinoplan
