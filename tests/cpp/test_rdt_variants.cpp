// The bidirectional RDT with gap closing and the resolution-complete RDT (rdt.hpp): every plan is
// re-simulated and re-checked here, independently of the planners' bookkeeping; the backward
// tree is checked against reverse-time integration (14.20); and the resolution-complete RDT is
// shown to reach a goal that the fixed discrete-time model provably cannot (a lattice argument).
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "kinoplan/io/scenario.hpp"
#include "kinoplan/planners/rdt.hpp"
#include "kinoplan/sim/integrators.hpp"
#include "kinoplan/sim/simulate.hpp"
#include "planner_test_support.hpp"

using kinoplan::planners::PlannerOptions;
using namespace planner_test;

namespace {

template <class F>
void on_scenario(const std::string& name, F&& f) {
  const kp::io::Scenario scenario = scenario_named(name);
  with_checker(scenario, [&](const auto& sys, const auto& checker) {
    using S = std::decay_t<decltype(sys)>;
    f(scenario, sys, checker, typename S::State(scenario.start));
  });
}

template <class S, class Result>
void require_same_controls(const Result& a, const Result& b) {
  REQUIRE(a.controls.segments().size() == b.controls.segments().size());
  for (std::size_t k = 0; k < a.controls.segments().size(); ++k) {
    REQUIRE(a.controls.segments()[k].action == b.controls.segments()[k].action);
    REQUIRE(a.controls.segments()[k].duration == b.controls.segments()[k].duration);
  }
  REQUIRE(a.stats.iterations == b.stats.iterations);
}

}  // namespace

TEST_CASE("the bidirectional RDT solves the built-in scenarios and every plan re-simulates into the goal",
          "[birdt]") {
  const PlannerOptions options = rdt_test_options(2);
  for (const std::string name :
       {"empty", "bug_trap", "forest", "point_mass_polygons", "narrow_corridor", "second_order_car"}) {
    on_scenario(name, [&](const auto& scenario, const auto& sys, const auto& checker, const auto& x0) {
      const auto result = kp::planners::rdt_bidirectional(sys, checker, x0, scenario.goal, scenario.bounds, options);
      INFO(name << ": " << result.message << ", " << result.stats.iterations << " iterations, " << result.stats.nodes
                << " nodes, " << result.stats.rejected_solutions << " refused connections");
      REQUIRE(result.exact);
      check_plan(scenario, sys, checker, x0, result, options.step, false);  // a steering bridge lasts any time
      REQUIRE(result.solutions.size() == 1);
      REQUIRE(result.solutions[0].cost == result.cost);
    });
  }
}

TEST_CASE("bidirectional gap closing never returns an invalid concatenation", "[birdt]") {
  // A connection tolerance of 2 (the car's goal box is 0.5 x 0.5 x 0.25) makes most connections
  // leave a gap the re-simulation cannot absorb: those must be refused, and what is returned must
  // still re-simulate into X_G without collision. The tricycle and the second-order car have no
  // steering function: their gaps are closed by plain concatenation.
  std::uint64_t refused = 0;
  for (std::uint64_t seed = 1; seed <= 2; ++seed) {
    PlannerOptions options = rdt_test_options(seed);
    options.connection_tolerance = 2.0;
    for (const std::string name : {"empty/tricycle", "second_order_car"}) {
      on_scenario(name, [&](const auto& scenario, const auto& sys, const auto& checker, const auto& x0) {
        const auto result = kp::planners::rdt_bidirectional(sys, checker, x0, scenario.goal, scenario.bounds, options);
        INFO(name << " seed " << seed << ": " << result.message);
        REQUIRE(result.exact);
        check_plan(scenario, sys, checker, x0, result, options.step);
        refused += result.stats.rejected_solutions;
      });
    }
  }
  REQUIRE(refused > 0);  // the refusal path was exercised
}

TEST_CASE("bidirectional gaps are closed exactly by the steering function where there is one", "[birdt]") {
  // The same wide tolerance for the Reeds-Shepp car (empty world, forest) and the Dubins car (bug
  // trap): a connection is bridged by the exact maneuver between the two trees' points, so the
  // plan contains maneuver segments that are not whole steps, and it re-simulates into X_G.
  int bridged = 0;
  for (std::uint64_t seed = 1; seed <= 2; ++seed) {
    PlannerOptions options = rdt_test_options(seed);
    options.connection_tolerance = 2.0;
    for (const std::string name : {"empty", "forest", "bug_trap"}) {
      on_scenario(name, [&](const auto& scenario, const auto& sys, const auto& checker, const auto& x0) {
        const auto result = kp::planners::rdt_bidirectional(sys, checker, x0, scenario.goal, scenario.bounds, options);
        INFO(name << " seed " << seed << ": " << result.message << ", " << result.stats.rejected_solutions
                  << " refused");
        REQUIRE(result.exact);
        check_plan(scenario, sys, checker, x0, result, options.step, false);
        for (const auto& segment : result.controls.segments()) {
          const double n = segment.duration / options.step;
          if (std::abs(n - std::round(n)) > 1e-6) {
            ++bridged;
            break;
          }
        }
      });
    }
  }
  REQUIRE(bridged >= 4);  // most of the six plans end through a bridge
}

TEST_CASE("the backward tree is integrated in reverse time and its edges lead forward to the goal root",
          "[birdt]") {
  PlannerOptions options = rdt_test_options(3);
  options.max_iterations = 600;
  options.goal_bias = 0.0;
  on_scenario("forest", [&](const auto& scenario, const auto& sys, const auto& checker, const auto& x0) {
    using S = std::decay_t<decltype(sys)>;
    using State = typename S::State;
    const auto result = kp::planners::rdt_bidirectional(sys, checker, x0, scenario.goal, scenario.bounds, options);
    const auto& tree = result.tree;
    REQUIRE(tree.swath_begin.size() == tree.states.size() + 1);
    // Two roots: x_I first, then the backward root (the goal centre, valid here) after the forward vertices.
    std::vector<std::size_t> roots;
    for (std::size_t v = 0; v < tree.states.size(); ++v)
      if (tree.parents[v] < 0) roots.push_back(v);
    REQUIRE(roots.size() == 2);
    REQUIRE(roots[0] == 0);
    const std::size_t b0 = roots[1];
    REQUIRE(manifold_gap(sys.topology(), tree.states[b0], State(scenario.goal.center())) == 0.0);
    REQUIRE(tree.states.size() - b0 > 10);  // the backward tree grew
    const kp::ReversedSystem<S> reversed(sys);
    kp::RK4 rk4;
    double reverse_gap = 0.0, forward_gap = 0.0;
    for (std::size_t v = b0 + 1; v < tree.states.size(); ++v) {
      const auto p = static_cast<std::size_t>(tree.parents[v]);
      REQUIRE(p >= b0);
      const double d = tree.durations[v];
      const int steps = static_cast<int>(std::llround(d / options.step));
      // The edge into v: reverse-time integration from the parent (exactly what the planner did).
      const State back = kp::advance(rk4, reversed, State(tree.states[p]), tree.actions[v], d, options.step);
      reverse_gap = std::max(reverse_gap, manifold_gap(sys.topology(), back, tree.states[v]));
      // Forward in time, the same action from v returns to the parent up to RK4's local error,
      // O(h^5) per step: for the car (speed 1, curvature <= tan(0.6)) far below 1e-8 per edge.
      const State ahead = kp::advance(rk4, sys, State(tree.states[v]), tree.actions[v], d, options.step);
      forward_gap = std::max(forward_gap, manifold_gap(sys.topology(), ahead, tree.states[p]));
      REQUIRE(tree.swath_begin[v + 1] - tree.swath_begin[v] == static_cast<std::size_t>(steps - 1));
    }
    CHECK(reverse_gap <= 1e-12);
    CHECK(forward_gap <= 1e-8);
  });
}

TEST_CASE("the resolution-complete RDT reaches a goal that the fixed discrete-time model cannot", "[rdt-rc]") {
  // A kinematic point x' = u, |u_i| <= 1, in the empty world. With the grid {-1, 0, 1}^2 of U and
  // the step h = 0.05, every state the RDT can reach (vertices and swath points: every edge is a
  // multiple of h at a speed in {-1, 0, 1}) lies on the lattice x_I + 0.05 Z^2. The goal ball of
  // radius 0.01 around x_I + (1.275, 0.725) is 0.025 sqrt(2) > 0.01 away from that lattice: the
  // fixed model can never reach it. Model 2 of the refinement (2^2 + 1 = 5 values per axis,
  // speeds +-0.5) reaches the lattice x_I + 0.025 Z^2, which contains the centre.
  kp::io::Scenario scenario = kp::io::builtin_scenario("empty");
  scenario.system = kp::systems::IntegratorChain<>(1, 2, 1.0);
  scenario.start = Eigen::Vector2d(2.0, 2.0);
  scenario.goal = kp::Goal::ball(Eigen::Vector2d(3.275, 2.725), 0.01, kp::Topology(2));
  scenario.bounds = kp::collision::StateBounds{Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(6.0, 6.0)};
  PlannerOptions options = rdt_test_options(4);
  options.max_iterations = 4000;
  options.resolution_iterations = 200;
  with_checker(scenario, [&](const auto& sys, const auto& checker) {
    using S = std::decay_t<decltype(sys)>;
    const typename S::State x0 = scenario.start;
    const auto fixed = kp::planners::rdt(sys, checker, x0, scenario.goal, scenario.bounds, options);
    REQUIRE_FALSE(fixed.exact);
    double off_lattice = 0.0;
    auto check_lattice = [&](const auto& x) {
      for (int i = 0; i < 2; ++i) {
        const double k = (x(i) - x0(i)) / 0.05;
        off_lattice = std::max(off_lattice, std::abs(k - std::round(k)));
      }
    };
    for (const auto& x : fixed.tree.states) check_lattice(x);
    for (const auto& x : fixed.tree.swath) check_lattice(x);
    REQUIRE(off_lattice < 1e-6);

    const auto refined = kp::planners::rdt_resolution_complete(sys, checker, x0, scenario.goal, scenario.bounds, options);
    INFO(refined.message << ", " << refined.stats.iterations << " iterations");
    REQUIRE(refined.exact);
    check_plan(scenario, sys, checker, x0, refined, options.step);
    bool half_speed = false;  // an action of a refined grid was used
    for (const auto& segment : refined.controls.segments())
      half_speed = half_speed || std::abs(std::abs(segment.action(0)) - 0.5) < 1e-12 ||
                   std::abs(std::abs(segment.action(1)) - 0.5) < 1e-12;
    REQUIRE(half_speed);
  });
}

TEST_CASE("plans of the second-order car are not refused for states on its speed and steering bounds",
          "[rdt]") {
  // Speed and steering are states with bounds |s| <= 1, |phi| <= 0.6 that the grid controls reach
  // exactly in exact arithmetic (s = 0.025 k, phi = 0.05 k); re-simulation rounds them to either
  // side, and before the bounds were closed up to rounding (StateConstraints::bound_slack) most
  // seeds failed with thousands of refused plans.
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    PlannerOptions options = rdt_test_options(seed);
    // The full swath, as when this was measured: with vertices only (the default for this
    // continuous U) the tree retries the same vertices on the goal's speed bound more often, and
    // each retry may flip there again (re-simulation merges equal actions into one segment, whose
    // substep (n h) / n can differ from the tree's (k h) / k by an ulp).
    options.swath_stride = 1;
    on_scenario("second_order_car", [&](const auto& scenario, const auto& sys, const auto& checker, const auto& x0) {
      const auto result = kp::planners::rdt(sys, checker, x0, scenario.goal, scenario.bounds, options);
      INFO("seed " << seed << ": " << result.message << ", " << result.stats.rejected_solutions << " refused");
      REQUIRE(result.exact);
      check_plan(scenario, sys, checker, x0, result, options.step);
      CHECK(result.stats.rejected_solutions <= 2);  // goal-boundary flips only
    });
  }
}

TEST_CASE("the resolution-complete RDT solves the built-in scenarios", "[rdt-rc]") {
  const PlannerOptions options = rdt_test_options(5);
  for (const std::string name : {"empty", "bug_trap", "forest", "point_mass_polygons"}) {
    on_scenario(name, [&](const auto& scenario, const auto& sys, const auto& checker, const auto& x0) {
      const auto result =
          kp::planners::rdt_resolution_complete(sys, checker, x0, scenario.goal, scenario.bounds, options);
      INFO(name << ": " << result.message << ", " << result.stats.iterations << " iterations");
      REQUIRE(result.exact);
      check_plan(scenario, sys, checker, x0, result, options.step);
    });
  }
}

TEST_CASE("the RDT variants are deterministic and refuse bad input", "[birdt][rdt-rc]") {
  on_scenario("forest", [&](const auto& scenario, const auto& sys, const auto& checker, const auto& x0) {
    using S = std::decay_t<decltype(sys)>;
    const PlannerOptions options = rdt_test_options(6);
    const auto a = kp::planners::rdt_bidirectional(sys, checker, x0, scenario.goal, scenario.bounds, options);
    const auto b = kp::planners::rdt_bidirectional(sys, checker, x0, scenario.goal, scenario.bounds, options);
    require_same_controls<S>(a, b);
    const auto c = kp::planners::rdt_resolution_complete(sys, checker, x0, scenario.goal, scenario.bounds, options);
    const auto d = kp::planners::rdt_resolution_complete(sys, checker, x0, scenario.goal, scenario.bounds, options);
    require_same_controls<S>(c, d);

    PlannerOptions bad = options;
    bad.connection_tolerance = -1.0;
    REQUIRE_THROWS_WITH(kp::planners::rdt_bidirectional(sys, checker, x0, scenario.goal, scenario.bounds, bad),
                        Catch::Contains("birdt: connection_tolerance"));
    bad = options;
    bad.max_models = 0;
    REQUIRE_THROWS_WITH(kp::planners::rdt_resolution_complete(sys, checker, x0, scenario.goal, scenario.bounds, bad),
                        Catch::Contains("rdt-rc: max_models"));
    typename S::State outside = x0;  // outside the bounds
    outside(0) = -5.0;
    REQUIRE_THROWS_WITH(kp::planners::rdt_bidirectional(sys, checker, outside, scenario.goal, scenario.bounds, options),
                        Catch::Contains("birdt: start is not valid"));
  });
}
