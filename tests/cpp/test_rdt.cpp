// The RDT under differential constraints (Figure 14.19) on the built-in scenarios. Every plan is
// checked independently of the planner's bookkeeping: its controls are re-simulated here with
// kinoplan::simulate, the final state tested with Goal::contains and the whole state trajectory
// with the scenario's validity checker; every vertex and swath point of the tree is recomputed by
// integrating the actions from the root (edge splitting must not change any state).
#include <catch2/catch.hpp>

#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <thread>
#include <variant>
#include <type_traits>
#include <utility>
#include <vector>

#include "kinoplan/core/action_set.hpp"
#include "kinoplan/core/goal.hpp"
#include "kinoplan/core/sampler.hpp"
#include "kinoplan/curves/reeds_shepp.hpp"
#include "kinoplan/io/scenario.hpp"
#include "kinoplan/planners/rdt.hpp"
#include "kinoplan/sim/integrators.hpp"
#include "kinoplan/sim/simulate.hpp"
#include "planner_test_support.hpp"

namespace kp = kinoplan;
using kinoplan::planners::LocalPlanner;
using kinoplan::planners::PlannerOptions;
using namespace planner_test;

namespace {

// Runs rdt on a built-in scenario and calls check(scenario, sys, checker, x0, result).
template <class F>
void plan_scenario(const std::string& name, const PlannerOptions& options, F&& check) {
  const kp::io::Scenario scenario = scenario_named(name);
  with_checker(scenario, [&](const auto& sys, const auto& checker) {
    using S = std::decay_t<decltype(sys)>;
    const typename S::State x0 = scenario.start;
    const auto result = kp::planners::rdt(sys, checker, x0, scenario.goal, scenario.bounds, options);
    check(scenario, sys, checker, x0, result);
  });
}

}  // namespace

TEST_CASE("RDT solves the built-in scenarios and every plan re-simulates into the goal", "[rdt]") {
  const PlannerOptions options = rdt_test_options(1);
  // The Dubins car (forward only) in the bug trap (it must turn around inside the cavity) and in the
  // forest.
  for (const std::string name : {"empty", "bug_trap", "point_mass_polygons", "forest", "forest/dubins",
                                 "narrow_corridor", "second_order_car"}) {
    plan_scenario(name, options, [&](const auto& scenario, const auto& sys, const auto& checker, const auto& x0,
                                     const auto& result) {
      INFO(name << ": " << result.message << ", " << result.stats.iterations << " iterations, "
                << result.stats.nodes << " nodes");
      REQUIRE(result.exact);
      check_plan(scenario, sys, checker, x0, result, options.step);
      REQUIRE(result.message == "goal reached");
      REQUIRE(result.stats.nodes == result.tree.states.size());
      REQUIRE(result.stats.iterations <= options.max_iterations);
      REQUIRE(result.stats.propagations > 0);
      if (name == "forest/dubins" || name == "bug_trap")  // the Dubins car never reverses
        for (const auto& segment : result.controls.segments()) REQUIRE(segment.action(0) >= 0.0);
    });
  }
}

TEST_CASE("RDT edge splitting keeps every vertex and swath state on the re-simulated trajectory", "[rdt]") {
  for (const std::string name : {"empty", "point_mass_polygons"}) {
    PlannerOptions options = rdt_test_options(3);
    options.max_iterations = 1500;  // a bushy tree, whether or not it is solved by then
    options.swath_stride = 1;       // every intermediate state can be split at
    options.goal_bias = 0.0;
    plan_scenario(name, options, [&](const auto&, const auto& sys, const auto&, const auto& x0, const auto& result) {
      INFO(name << ": " << result.stats.nodes << " nodes, " << result.stats.splits << " splits");
      REQUIRE(result.stats.splits > 10);  // the test exercises splitting
      check_tree_consistency(sys, x0, result, options.step);
    });
  }
}

TEST_CASE("RDT is deterministic for a seed and differs between seeds", "[rdt]") {
  for (const std::string name : {"empty", "point_mass_polygons"})
    for (const LocalPlanner lpm : {LocalPlanner::best_control, LocalPlanner::random_control}) {
      INFO(name << (lpm == LocalPlanner::best_control ? " best control" : " random control"));
      PlannerOptions options = rdt_test_options(7);
      options.local_planner = lpm;
      options.max_iterations = 3000;
      using Controls = std::vector<std::pair<Eigen::VectorXd, double>>;
      auto controls_of = [&](std::uint64_t seed) {
        Controls out;
        PlannerOptions o = options;
        o.seed = seed;
        plan_scenario(name, o, [&](const auto&, const auto&, const auto&, const auto&, const auto& result) {
          REQUIRE(result.solved);
          for (const auto& s : result.controls.segments()) out.emplace_back(Eigen::VectorXd(s.action), s.duration);
          out.emplace_back(Eigen::VectorXd::Constant(1, static_cast<double>(result.stats.nodes)),
                           static_cast<double>(result.stats.iterations));
        });
        return out;
      };
      const Controls a = controls_of(11), b = controls_of(11), c = controls_of(12);
      REQUIRE(a == b);
      REQUIRE(a != c);
    }
}

TEST_CASE("RDT with random controls solves the empty scenario", "[rdt]") {
  PlannerOptions options = rdt_test_options(5);
  options.local_planner = LocalPlanner::random_control;
  plan_scenario("empty", options, [&](const auto& scenario, const auto& sys, const auto& checker, const auto& x0,
                                      const auto& result) {
    REQUIRE(result.exact);
    check_plan(scenario, sys, checker, x0, result, options.step);
  });
}

TEST_CASE("RDT with a random subset of the control grid per extension solves the point mass", "[rdt]") {
  PlannerOptions options = rdt_test_options(4);
  options.grid_candidates = 2;  // of the 9 grid controls
  options.random_controls = 1;
  plan_scenario("point_mass_polygons", options, [&](const auto& scenario, const auto& sys, const auto& checker,
                                                    const auto& x0, const auto& result) {
    REQUIRE(result.exact);
    check_plan(scenario, sys, checker, x0, result, options.step);
  });
}

TEST_CASE("RDT stopped early returns the point of the tree nearest the goal", "[rdt]") {
  PlannerOptions options = rdt_test_options(2);
  options.max_iterations = 40;
  options.goal_bias = 0.0;
  plan_scenario("forest", options, [&](const auto& scenario, const auto& sys, const auto& checker, const auto& x0,
                                       const auto& result) {
    REQUIRE(result.message == "iteration limit");
    REQUIRE(result.stats.iterations == 40);
    REQUIRE_FALSE(result.exact);
    check_plan(scenario, sys, checker, x0, result, options.step);
    // Brute force over every vertex and swath point.
    double nearest = std::numeric_limits<double>::infinity();
    for (const auto& x : result.tree.states) nearest = std::min(nearest, scenario.goal.distance(x));
    for (const auto& x : result.tree.swath) nearest = std::min(nearest, scenario.goal.distance(x));
    REQUIRE(result.goal_distance == Approx(nearest).margin(1e-12));
    REQUIRE(result.goal_distance > 0.0);
  });
}

TEST_CASE("RDT stops when cancelled from another thread", "[rdt]") {
  // A goal of measure zero (all tolerances 0 around a state no primitive hits): never reached.
  const kp::io::Scenario scenario = kp::io::builtin_scenario("empty");
  const kp::Goal unreachable = kp::Goal::box(Eigen::Vector3d(17.01234, 16.98765, 1.2345), Eigen::Vector3d::Zero(),
                                             scenario.goal.topology());
  std::atomic<bool> cancel{false};
  PlannerOptions options = rdt_test_options(0);
  options.time_limit = 30.0;
  options.max_iterations = std::numeric_limits<std::uint64_t>::max();
  options.cancel = &cancel;
  with_checker(scenario, [&](const auto& sys, const auto& checker) {
    using S = std::decay_t<decltype(sys)>;
    const typename S::State x0 = scenario.start;
    std::thread canceller([&] {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      cancel.store(true);
    });
    const auto started = std::chrono::steady_clock::now();
    const auto result = kp::planners::rdt(sys, checker, x0, unreachable, scenario.bounds, options);
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    canceller.join();
    REQUIRE(result.message == "cancelled");
    REQUIRE(elapsed < 5.0);
    REQUIRE(result.stats.iterations > 0);
    REQUIRE_FALSE(result.exact);
    // Already cancelled: not a single iteration.
    const auto again = kp::planners::rdt(sys, checker, x0, unreachable, scenario.bounds, options);
    REQUIRE(again.message == "cancelled");
    REQUIRE(again.stats.iterations == 0);
    REQUIRE_FALSE(again.solved);
  });
}

TEST_CASE("RDT honours the time limit", "[rdt]") {
  const kp::io::Scenario scenario = kp::io::builtin_scenario("empty");
  const kp::Goal unreachable = kp::Goal::box(Eigen::Vector3d(17.01234, 16.98765, 1.2345), Eigen::Vector3d::Zero(),
                                             scenario.goal.topology());
  PlannerOptions options = rdt_test_options(0);
  options.time_limit = 0.2;
  options.max_iterations = std::numeric_limits<std::uint64_t>::max();
  with_checker(scenario, [&](const auto& sys, const auto& checker) {
    using S = std::decay_t<decltype(sys)>;
    const auto result = kp::planners::rdt(sys, checker, typename S::State(scenario.start), unreachable,
                                          scenario.bounds, options);
    REQUIRE(result.message == "time limit");
    REQUIRE(result.time >= 0.2);
    REQUIRE(result.time < 2.0);
  });
}

TEST_CASE("RDT refuses bad options and bad problems with clear messages", "[rdt]") {
  const kp::io::Scenario scenario = kp::io::builtin_scenario("empty");
  with_checker(scenario, [&](const auto& sys, const auto& checker) {
    using S = std::decay_t<decltype(sys)>;
    const typename S::State x0 = scenario.start;
    auto plan = [&](const PlannerOptions& o) {
      return kp::planners::rdt(sys, checker, x0, scenario.goal, scenario.bounds, o);
    };
    auto with = [](auto change) {
      PlannerOptions o;
      o.max_iterations = 10;
      change(o);
      return o;
    };
    using Catch::Matchers::Contains;
    REQUIRE_THROWS_WITH(plan(with([](auto& o) { o.time_limit = 0.0; })), Contains("rdt: time_limit must be positive"));
    REQUIRE_THROWS_WITH(plan(with([](auto& o) { o.time_limit = std::nan(""); })), Contains("time_limit"));
    REQUIRE_THROWS_WITH(plan(with([](auto& o) { o.max_iterations = 0; })), Contains("rdt: max_iterations"));
    REQUIRE_THROWS_WITH(plan(with([](auto& o) { o.goal_bias = 1.5; })), Contains("rdt: goal_bias must lie in [0, 1]"));
    REQUIRE_THROWS_WITH(plan(with([](auto& o) { o.step = -0.1; })), Contains("rdt: step must be positive"));
    REQUIRE_THROWS_WITH(plan(with([](auto& o) { o.primitive_duration = 0.0; })),
                        Contains("rdt: primitive_duration must be positive"));
    REQUIRE_THROWS_WITH(plan(with([](auto& o) { o.primitive_duration = 0.12; })),
                        Contains("primitive_duration (0.12) must be a positive integer multiple of step (0.05)"));
    REQUIRE_THROWS_WITH(plan(with([](auto& o) { o.primitive_duration = 0.01; })), Contains("multiple of step"));
    REQUIRE_THROWS_WITH(plan(with([](auto& o) { o.random_controls = -1; })), Contains("rdt: random_controls"));
    REQUIRE_THROWS_WITH(plan(with([](auto& o) { o.max_candidates = 0; })), Contains("rdt: max_candidates"));
    REQUIRE_THROWS_WITH(plan(with([](auto& o) { o.grid_candidates = -1; })), Contains("rdt: grid_candidates must be non-negative"));
    REQUIRE_THROWS_WITH(plan(with([](auto& o) { o.obstacle_fraction = 0.0; })), Contains("rdt: obstacle_fraction"));
    REQUIRE_THROWS_WITH(plan(with([](auto& o) { o.obstacle_fraction = 1.5; })), Contains("rdt: obstacle_fraction"));
    REQUIRE_THROWS_WITH(plan(with([](auto& o) { o.curve_metric = o.block_sum_metric = true; })),
                        Contains("rdt: curve_metric and block_sum_metric exclude each other"));
    REQUIRE_THROWS_WITH(plan(with([](auto& o) { o.goal_steer = -0.1; })), Contains("rdt: goal_steer must lie in [0, 1]"));
    REQUIRE_THROWS_WITH(plan(with([](auto& o) { o.goal_steer = 1.5; })), Contains("rdt: goal_steer must lie in [0, 1]"));
    REQUIRE_THROWS_WITH(plan(with([](auto& o) { o.goal_steer = std::nan(""); })), Contains("rdt: goal_steer"));
    REQUIRE_NOTHROW(plan(with([](auto& o) { o.primitive_duration = 0.15; })));  // 3 steps, despite rounding
    // Bad problems (the empty scenario's system is a SimpleCar).
    if constexpr (std::is_same_v<S, kp::systems::SimpleCar>) {
      const PlannerOptions ok = with([](auto&) {});
      REQUIRE_THROWS_WITH(kp::planners::rdt(sys, checker, typename S::State(-5.0, -5.0, 0.0), scenario.goal,
                                            scenario.bounds, ok),
                          Contains("rdt: start is not valid"));
      REQUIRE_THROWS_WITH(kp::planners::rdt(sys, checker, typename S::State(1.0, std::nan(""), 0.0), scenario.goal,
                                            scenario.bounds, ok),
                          Contains("rdt: start must be finite"));
      kp::collision::StateBounds unbounded = scenario.bounds;
      unbounded.upper(0) = std::numeric_limits<double>::infinity();
      REQUIRE_THROWS_WITH(kp::planners::rdt(sys, checker, x0, scenario.goal, unbounded, ok),
                          Contains("rdt: sample_bounds must be finite"));
      kp::collision::StateBounds short_bounds{Eigen::VectorXd::Zero(2), Eigen::VectorXd::Ones(2)};
      REQUIRE_THROWS_WITH(kp::planners::rdt(sys, checker, x0, scenario.goal, short_bounds, ok),
                          Contains("rdt: sample_bounds.lower has dimension 2, expected 3"));
      const kp::Goal goal4 = kp::Goal::ball(Eigen::VectorXd::Zero(4), 1.0, kp::Topology(4));
      REQUIRE_THROWS_WITH(kp::planners::rdt(sys, checker, x0, goal4, scenario.bounds, ok),
                          Contains("rdt: goal has dimension 4, expected 3"));
    } else {
      FAIL("the empty scenario should have a SimpleCar");
    }
  });
}

TEST_CASE("Goal-biased samples lie in the goal region", "[rdt]") {
  kp::Topology topology(4);
  topology.set_real(0, 0.0, 10.0).set_real(1, 0.0, 10.0).set_angle(2).set_real(3, -1.0, 1.0);
  topology.set_weight(3, 0.5);
  kp::RandomSampler<Eigen::Vector4d> sampler(topology, 3);
  const double inf = std::numeric_limits<double>::infinity();
  const kp::Goal box =
      kp::Goal::box(Eigen::Vector4d(5.0, 9.5, 3.0, 0.0), Eigen::Vector4d(0.5, 1.0, 0.4, inf), topology);
  const kp::Goal ball = kp::Goal::ball(Eigen::Vector4d(5.0, 5.0, -3.1, 0.5), 0.7, topology);
  double spread_angle = 0.0, spread_free = 0.0;
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector4d a = kp::planners::detail::sample_goal<Eigen::Vector4d>(box, sampler);
    REQUIRE(box.contains(a));
    REQUIRE((a(2) > -kp::pi && a(2) <= kp::pi));  // wrapped
    spread_free = std::max(spread_free, std::abs(a(3)));
    const Eigen::Vector4d b = kp::planners::detail::sample_goal<Eigen::Vector4d>(ball, sampler);
    REQUIRE(ball.contains(b));
    REQUIRE((b(2) > -kp::pi && b(2) <= kp::pi));
    spread_angle = std::max(spread_angle, std::abs(kp::wrap_angle(b(2) + 3.1)));
  }
  REQUIRE(spread_free > 0.9);    // the free coordinate covers its sample range [-1, 1]
  REQUIRE(spread_angle > 0.6);   // the ball is filled up to its radius, across the angle wrap
}

TEST_CASE("The control grid respects restricted coordinates and the box", "[rdt]") {
  kp::ActionSet<2> set(Eigen::Vector2d(-1.0, -0.5), Eigen::Vector2d(1.0, 0.5));
  set.restrict_values(0, {-1.0, 0.0, 1.0});
  const auto grid = kp::planners::detail::candidate_controls<Eigen::Vector2d>(set, "test");
  REQUIRE(grid.size() == 9);
  for (const auto& u : grid) REQUIRE(set.contains(u));
  for (std::size_t i = 0; i < grid.size(); ++i)
    for (std::size_t j = i + 1; j < grid.size(); ++j) REQUIRE(grid[i] != grid[j]);
  using A1 = kp::ActionSet<1>::Action;
  kp::ActionSet<1> unbounded(A1(-std::numeric_limits<double>::infinity()), A1(1.0));
  REQUIRE_THROWS_WITH(kp::planners::detail::candidate_controls<A1>(unbounded, "rdt"),
                      Catch::Matchers::Contains("rdt: the action set has no U_d and coordinate 0"));
}

TEST_CASE("RDT goal steering: the first vertex's Reeds-Shepp shot reaches the goal centre in the empty world",
          "[rdt][goal_steer]") {
  // The empty world's car has continuous speeds: its exact steering is the Reeds-Shepp path of
  // radius L / tan(phi_max). With goal_steer = 1 and no goal bias, the first extension's vertex
  // shoots, and in an empty world the shot is free: one iteration, and the plan is the primitive
  // followed by the shortest Reeds-Shepp path from the vertex to the centre of X_G.
  PlannerOptions options = rdt_test_options(3);
  options.goal_bias = 0.0;
  options.goal_steer = 1.0;
  const bool bidirectional = GENERATE(false, true);
  CAPTURE(bidirectional);
  const kp::io::Scenario scenario = scenario_named("empty");
  with_checker(scenario, [&](const auto& sys, const auto& checker) {
    using S = std::decay_t<decltype(sys)>;
    if constexpr (std::is_same_v<S, kp::systems::SimpleCar>) {
      const Eigen::Vector3d x0 = scenario.start;
      const auto result = bidirectional
                              ? kp::planners::rdt_bidirectional(sys, checker, x0, scenario.goal, scenario.bounds, options)
                              : kp::planners::rdt(sys, checker, x0, scenario.goal, scenario.bounds, options);
      INFO(result.message << ", " << result.stats.iterations << " iterations");
      REQUIRE(result.exact);
      check_plan(scenario, sys, checker, x0, result, options.step, false);
      REQUIRE(result.stats.iterations == 1);
      REQUIRE(result.stats.goal_shots == 1);
      // The plan: one primitive of Delta t to the vertex, then the Reeds-Shepp path from there.
      const auto& segments = result.controls.segments();
      REQUIRE(segments.front().duration == Approx(options.primitive_duration).epsilon(1e-12));
      kp::RK4 rk4;
      const Eigen::Vector3d vertex =
          kp::simulate(sys, x0, [&] {
            kp::ActionTrajectory<2> first;
            first.append(segments.front().action, segments.front().duration);
            return first;
          }(), rk4, options.step).final_state();
      const Eigen::Vector3d centre = scenario.goal.center();
      const double radius = sys.minimum_turning_radius();
      const kp::curves::CurvePath curve = kp::curves::reeds_shepp(vertex, centre, radius);
      REQUIRE(static_cast<int>(segments.size()) == 1 + curve.size());
      REQUIRE(result.cost == Approx(options.primitive_duration + curve.length() / sys.parameters().max_speed)
                                 .epsilon(1e-12));
      // It ends at the centre (RK4's error over the arcs only), well inside the tolerance box.
      REQUIRE(manifold_gap(sys.topology(), result.trajectory.final_state(), centre) < 1e-6);
    } else {
      FAIL("the empty scenario should have a SimpleCar");
    }
  });
}

TEST_CASE("RDT goal steering solves the point mass with time-optimal shots, and is ignored without steering",
          "[rdt][goal_steer]") {
  // The double integrator's shot is bang-coast-bang on each axis: RK4 integrates it exactly, so
  // a plan ended by a shot ends at the centre of X_G to rounding (the tree alone stops at the
  // goal's boundary). Whether a shot or the tree gets there first depends on the seed: among the
  // first eight seeds some plan must end by a shot.
  int by_shot = 0;
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    PlannerOptions options = rdt_test_options(seed);
    options.goal_steer = 0.2;
    plan_scenario("point_mass_polygons", options, [&](const auto& scenario, const auto& sys, const auto& checker,
                                                      const auto& x0, const auto& result) {
      INFO("seed " << seed << ": " << result.message << ", " << result.stats.goal_shots << " shots");
      REQUIRE(result.exact);
      check_plan(scenario, sys, checker, x0, result, options.step, false);
      REQUIRE(result.stats.goal_shots > 0);
      const Eigen::VectorXd end = result.trajectory.final_state();
      if ((end - scenario.goal.center()).cwiseAbs().maxCoeff() < 1e-9) ++by_shot;
    });
  }
  REQUIRE(by_shot > 0);
  // The second-order car has no steering function: goal_steer changes nothing, not even the
  // random sequence.
  auto controls_of = [&](double goal_steer) {
    PlannerOptions o = rdt_test_options(2);
    o.goal_steer = goal_steer;
    std::vector<std::pair<Eigen::VectorXd, double>> out;
    plan_scenario("second_order_car", o, [&](const auto&, const auto&, const auto&, const auto&, const auto& result) {
      REQUIRE(result.exact);
      REQUIRE(result.stats.goal_shots == 0);
      for (const auto& s : result.controls.segments()) out.emplace_back(Eigen::VectorXd(s.action), s.duration);
    });
    return out;
  };
  REQUIRE(controls_of(1.0) == controls_of(0.0));
}
