#pragma once
// Helpers shared by the planner tests (test_rdt.cpp, test_sst.cpp): the tested systems, built-in
// scenarios by name, and the independent re-simulation and re-check of a returned plan and of a
// returned search tree.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <variant>
#include <vector>

#include "kinoplan/io/scenario.hpp"
#include "kinoplan/planners/common.hpp"
#include "kinoplan/sim/integrators.hpp"
#include "kinoplan/sim/simulate.hpp"

namespace kp = kinoplan;

namespace planner_test {

// Largest coordinate difference along the manifold (angles the short way round).
template <class A, class B>
double manifold_gap(const kp::Topology& topology, const A& a, const B& b) {
  Eigen::VectorXd d(a.size());
  topology.difference(a, b, d);
  return d.cwiseAbs().maxCoeff();
}

// The systems of the scenarios used here; the planner is instantiated for these only (compile
// time), and a scenario of another system fails the test.
template <class S>
constexpr bool tested_system = std::is_same_v<S, kp::systems::SimpleCar> ||
                               std::is_same_v<S, kp::systems::DifferentialDrive> ||
                               std::is_same_v<S, kp::systems::IntegratorChain<>> ||
                               std::is_same_v<S, kp::systems::IntegratorChain<2, 2>> ||
                               std::is_same_v<S, kp::systems::SecondOrderCar>;

[[noreturn]] inline void unsupported(const std::string& name) {
  throw std::logic_error("scenario " + name + " has a system this test does not instantiate");
}

// Calls f(sys, checker) for a scenario of a tested system. (The else branch is a plain function:
// GCC 12 exhausts memory on FAIL or a throw expression written out there.)
template <class F>
void with_checker(const kp::io::Scenario& scenario, F&& f) {
  kp::io::visit_checker(scenario, [&](const auto& sys, const auto& checker) {
    using S = std::decay_t<decltype(sys)>;
    if constexpr (tested_system<S>)
      f(sys, checker);
    else
      unsupported(scenario.name);
  });
}

// A built-in scenario; "name/speeds" gives its simple car the speeds named ("bug_trap/reeds_shepp"),
// or replaces its system by a simple car with those speeds.
inline kp::io::Scenario scenario_named(const std::string& spec) {
  const auto slash = spec.find('/');
  kp::io::Scenario scenario = kp::io::builtin_scenario(spec.substr(0, slash));
  if (slash != std::string::npos) {
    // A scenario of another system gets the default simple car (as kinoplan-bench plan does for
    // "narrow_corridor/reeds_shepp").
    const auto* car = std::get_if<kp::systems::SimpleCar>(&scenario.system);
    kp::systems::SimpleCarParameters p = car ? car->parameters() : kp::systems::SimpleCarParameters{};
    p.speeds = kp::systems::car_speeds(spec.substr(slash + 1));
    scenario.system = kp::systems::SimpleCar(p);
  }
  return scenario;
}

// The options of the RDT tests: seed, no time limit (the iteration limit decides, so
// runs are deterministic), goal bias 0.1, Delta t = 0.5 s of RK4 steps h = 0.05 s.
inline kp::planners::PlannerOptions rdt_test_options(std::uint64_t seed) {
  kp::planners::PlannerOptions options;
  options.seed = seed;
  options.time_limit = std::numeric_limits<double>::infinity();  // a loaded machine must not cut runs short
  options.max_iterations = 200000;
  options.goal_bias = 0.1;
  options.primitive_duration = 0.5;
  options.step = 0.05;
  return options;
}

// The plan re-simulated here, independently: ends in X_G (or, for an approximate plan, where the
// result says) and is valid; its actions lie in U and (unless `whole_steps` is false: a plan ending
// with an exact steering maneuver, PlannerOptions::goal_steer) last multiples of h.
template <class S, class Checker, class Result>
void check_plan(const kp::io::Scenario& scenario, const S& sys, const Checker& checker,
                const typename S::State& x0, const Result& result, double h, bool whole_steps = true) {
  REQUIRE(result.solved);
  for (const auto& segment : result.controls.segments()) {
    REQUIRE(sys.action_set().contains(segment.action));
    const double n = segment.duration / h;
    if (whole_steps) REQUIRE(std::abs(n - std::round(n)) < 1e-9 * std::round(n));
  }
  kp::RK4 rk4;
  const auto trajectory = kp::simulate(sys, x0, result.controls, rk4, h);
  REQUIRE(checker.trajectory_valid(trajectory).valid);
  REQUIRE(scenario.goal.contains(trajectory.final_state()) == result.exact);
  REQUIRE(manifold_gap(sys.topology(), trajectory.final_state(), result.trajectory.final_state()) == 0.0);
  REQUIRE(result.cost == Approx(result.controls.duration()).epsilon(1e-15));
}

// Every vertex is the integration of the actions from the root to it, and every swath point the
// integration of its edge's action from the parent for k steps of h (to 1e-12).
template <class S, class Result>
void check_tree_consistency(const S& sys, const typename S::State& x0, const Result& result, double h) {
  const auto& tree = result.tree;
  REQUIRE(tree.states.size() == tree.parents.size());
  REQUIRE(tree.swath_begin.size() == tree.states.size() + 1);
  REQUIRE(manifold_gap(sys.topology(), tree.states[0], x0) == 0.0);
  kp::RK4 rk4;
  double worst = 0.0;
  for (std::size_t v = 1; v < tree.states.size(); ++v) {
    std::vector<std::size_t> path;
    for (int w = static_cast<int>(v); w > 0; w = tree.parents[static_cast<std::size_t>(w)]) {
      REQUIRE(tree.parents[static_cast<std::size_t>(w)] < static_cast<int>(tree.states.size()));
      path.push_back(static_cast<std::size_t>(w));
    }
    kp::ActionTrajectoryOf<S> controls;
    for (auto it = path.rbegin(); it != path.rend(); ++it) controls.append(tree.actions[*it], tree.durations[*it]);
    const auto x = kp::simulate(sys, x0, controls, rk4, h).final_state();
    worst = std::max(worst, manifold_gap(sys.topology(), x, tree.states[v]));
    // Intermediate points of the edge into v, from the parent's (recomputed) state.
    const auto& parent = tree.states[static_cast<std::size_t>(tree.parents[v])];
    for (std::size_t j = tree.swath_begin[v]; j < tree.swath_begin[v + 1]; ++j) {
      const double k = static_cast<double>(j - tree.swath_begin[v] + 1);
      const auto xk = kp::advance(rk4, sys, typename S::State(parent), tree.actions[v], k * h, h);
      worst = std::max(worst, manifold_gap(sys.topology(), xk, tree.swath[j]));
    }
    // The swath of v has one point per interior step.
    const double steps = tree.durations[v] / h;
    REQUIRE(tree.swath_begin[v + 1] - tree.swath_begin[v] == static_cast<std::size_t>(std::llround(steps)) - 1);
  }
  REQUIRE(worst <= 1e-12);
}

}  // namespace planner_test
