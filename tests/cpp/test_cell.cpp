// The cell-based search of Section 14.4.2 (planners/cell.hpp, Figure 14.17), checked against
// mathematics: its Dubins-car plans against the Dubins lengths (Implementation 17: the exact
// shortest path to the plan's own final state is a lower bound, and a fine search comes close to
// it), at most one vertex per cell, refinement solving what the first resolution cannot, and every
// plan re-simulated and re-checked independently.
#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "kinoplan/collision/world.hpp"
#include "kinoplan/core/goal.hpp"
#include "kinoplan/curves/dubins.hpp"
#include "kinoplan/io/scenario.hpp"
#include "kinoplan/planners/cell.hpp"
#include "kinoplan/planners/plan.hpp"
#include "planner_test_support.hpp"

using kinoplan::planners::PlannerOptions;
using namespace planner_test;
using Catch::Matchers::Contains;

namespace {

PlannerOptions cell_options() {
  PlannerOptions options;
  options.time_limit = 60.0;
  options.max_iterations = 20000000;
  options.primitive_duration = 0.5;
  options.step = 0.05;
  options.max_refinements = 0;
  return options;
}

template <class F>
void on_car(const kp::io::Scenario& scenario, F&& f) {
  with_checker(scenario, [&](const auto& sys, const auto& checker) {
    using S = std::decay_t<decltype(sys)>;
    if constexpr (std::is_same_v<S, kp::systems::SimpleCar>) f(sys, checker);
    else FAIL("a simple-car scenario was expected");
  });
}

}  // namespace

TEST_CASE("Cell search solves the bug trap with at most one vertex per cell", "[cell]") {
  const kp::io::Scenario scenario = kp::io::builtin_scenario("bug_trap");
  const PlannerOptions options = cell_options();
  on_car(scenario, [&](const auto& sys, const auto& checker) {
    using S = std::decay_t<decltype(sys)>;
    kp::planners::detail::CellSearchRun<S, std::decay_t<decltype(checker)>> run(
        sys, checker, typename S::State(scenario.start), scenario.goal, scenario.bounds, options);
    const auto result = run.run();
    INFO(result.message << ", " << result.stats.nodes << " vertices, cost " << result.cost);
    REQUIRE(result.exact);
    check_plan(scenario, sys, checker, typename S::State(scenario.start), result, options.step);
    check_tree_consistency(sys, typename S::State(scenario.start), result, options.step);
    // Every vertex but the last (in X_G, not entered into the cells) has a cell of its own.
    const auto vertices = run.vertex_states();
    std::set<std::uint64_t> cells;
    for (std::size_t v = 0; v + 1 < vertices.size(); ++v) REQUIRE(cells.insert(run.cell_of(vertices[v])).second);
    REQUIRE(scenario.goal.contains(vertices.back()));
    // The Dubins car never reverses.
    for (const auto& segment : result.controls.segments()) REQUIRE(segment.action(0) > 0.0);
  });
}

TEST_CASE("A fine cell search recovers the Dubins lengths (Implementation 17)", "[cell]") {
  // The Dubins car of the bug trap (unit speed, turning radius L / tan(phi_max)) in an empty
  // world, from (10, 10, 0) to four goals (boxes 0.25 m and 0.1 rad across each way). The plan is
  // a path of the car to its own final state x_f, so it is never shorter than the Dubins path to
  // x_f; with 128 cells per axis and Delta t = 0.25 s it is within 5% of it (measured: 0.8% to
  // 4.0% over these goals).
  kp::io::Scenario scenario = kp::io::builtin_scenario("bug_trap");
  scenario.world = std::make_shared<kp::collision::World2D>();
  scenario.start << 10.0, 10.0, 0.0;
  PlannerOptions options = cell_options();
  options.cells_per_axis = 128;
  options.primitive_duration = 0.25;
  const std::array<std::array<double, 3>, 4> goals = {
      {{14.0, 12.0, kp::pi / 2}, {6.0, 13.0, kp::pi}, {12.0, 6.0, -kp::pi / 2}, {15.0, 10.0, 0.0}}};
  on_car(scenario, [&](const auto& sys, const auto& checker) {
    using S = std::decay_t<decltype(sys)>;
    const double radius = sys.minimum_turning_radius();
    for (const auto& g : goals) {
      Eigen::VectorXd center(3), tolerance(3);
      center << g[0], g[1], g[2];
      tolerance << 0.25, 0.25, 0.1;
      kp::io::Scenario problem = scenario;
      problem.goal = kp::Goal::box(center, tolerance, scenario.goal.topology());
      const auto result = kp::planners::cell_search(sys, checker, typename S::State(problem.start), problem.goal,
                                                    problem.bounds, options);
      REQUIRE(result.exact);
      check_plan(problem, sys, checker, typename S::State(problem.start), result, options.step);
      const kp::curves::Pose from(problem.start(0), problem.start(1), problem.start(2));
      const auto& x = result.trajectory.final_state();
      const double shortest = kp::curves::dubins_distance(from, kp::curves::Pose(x(0), x(1), x(2)), radius);
      INFO("goal " << g[0] << ", " << g[1] << ", " << g[2] << ": plan " << result.cost << ", Dubins " << shortest
                   << ", " << result.stats.nodes << " vertices");
      REQUIRE(result.cost >= shortest - 1e-9);  // unit speed: time = length
      REQUIRE(result.cost <= 1.05 * shortest);
      WARN("cell search to (" << g[0] << ", " << g[1] << ", " << g[2] << "): plan " << result.cost
                              << ", Dubins length to its end " << shortest << ", ratio " << result.cost / shortest);
    }
  });
}

TEST_CASE("Cell search refines its cells and Delta t until it solves", "[cell]") {
  // With 2 cells per axis (10 m by 10 m by 180 degrees) the search graph has at most 8 vertices
  // and exhausts its cells far from the goal. Each refinement halves the cells and Delta t
  // together, from 8 s (a primitive still leaves its cell: Section 14.4.2, "Resolution issues"),
  // until the car gets out of the bug trap.
  const kp::io::Scenario scenario = kp::io::builtin_scenario("bug_trap");
  PlannerOptions options = cell_options();
  options.cells_per_axis = 2;
  options.primitive_duration = 8.0;
  on_car(scenario, [&](const auto& sys, const auto& checker) {
    using S = std::decay_t<decltype(sys)>;
    const typename S::State x0(scenario.start);
    const auto coarse = kp::planners::cell_search(sys, checker, x0, scenario.goal, scenario.bounds, options);
    REQUIRE(coarse.message == "cells exhausted");
    REQUIRE_FALSE(coarse.exact);
    options.max_refinements = 6;
    kp::planners::detail::CellSearchRun<S, std::decay_t<decltype(checker)>> run(sys, checker, x0, scenario.goal,
                                                                                 scenario.bounds, options);
    const auto refined = run.run();
    INFO(refined.message << " with " << run.cells_per_axis() << " cells per axis");
    REQUIRE(refined.exact);
    REQUIRE(coarse.stats.nodes <= 8);
    REQUIRE(run.cells_per_axis() > 2);
    check_plan(scenario, sys, checker, x0, refined, options.step);
    // Deterministic.
    const auto again = kp::planners::cell_search(sys, checker, x0, scenario.goal, scenario.bounds, options);
    REQUIRE(again.cost == refined.cost);
    REQUIRE(again.stats.nodes == refined.stats.nodes);
  });
}

TEST_CASE("Backward and bidirectional cell search solve and their backward trees run in reverse time", "[cell]") {
  // The Dubins car (the trees' gap closed by a Dubins maneuver), the tricycle (no steering
  // function: the gap, less than a cell, is left to the re-simulation) and the continuous-speed
  // car of the empty world, each backward and bidirectional.
  const std::string spec = GENERATE(std::string("bug_trap"), std::string("bug_trap/tricycle"), std::string("empty"));
  const auto direction = GENERATE(kp::planners::CellDirection::backward, kp::planners::CellDirection::bidirectional);
  CAPTURE(spec, static_cast<int>(direction));
  const kp::io::Scenario scenario = scenario_named(spec);
  PlannerOptions options = cell_options();
  options.max_refinements = 3;
  on_car(scenario, [&](const auto& sys, const auto& checker) {
    using S = std::decay_t<decltype(sys)>;
    const typename S::State x0(scenario.start);
    const auto result = kp::planners::cell_search(sys, checker, x0, scenario.goal, scenario.bounds, options, direction);
    INFO(result.message << ", " << result.stats.nodes << " vertices, cost " << result.cost);
    REQUIRE(result.exact);
    check_plan(scenario, sys, checker, x0, result, options.step, false);
    // The exported tree holds both: the backward tree's root is the centre of X_G (parent -1),
    // and each backward edge, integrated forward in time from its vertex, reaches its parent.
    const auto& tree = result.tree;
    std::size_t back_root = 0;
    for (std::size_t v = 1; v < tree.states.size(); ++v)
      if (tree.parents[v] < 0) back_root = v;
    REQUIRE(back_root > 0);
    if (direction == kp::planners::CellDirection::backward) REQUIRE(back_root == 1);  // the forward tree is x_I
    REQUIRE(manifold_gap(sys.topology(), tree.states[back_root], scenario.goal.center()) == 0.0);
    kp::RK4 rk4;
    double worst = 0.0;
    for (std::size_t v = back_root + 1; v < tree.states.size(); ++v) {
      const auto parent = static_cast<std::size_t>(tree.parents[v]);
      REQUIRE(parent >= back_root);
      const auto x = kp::advance(rk4, sys, typename S::State(tree.states[v]), tree.actions[v], tree.durations[v],
                                 options.step);
      worst = std::max(worst, manifold_gap(sys.topology(), x, tree.states[parent]));
    }
    REQUIRE(worst < 1e-6);
  });
}

TEST_CASE("Bidirectional cell search by name, and a goal centre in collision", "[cell]") {
  PlannerOptions options = cell_options();
  const auto solved = [&](const kp::io::Scenario& scenario, const std::string& planner) {
    return kp::planners::plan_scenario(scenario, planner, options, [](const auto&, const auto&, const auto& r) {
      return std::make_pair(r.exact, r.message);
    });
  };
  REQUIRE(solved(kp::io::builtin_scenario("bug_trap"), "cell-bidirectional").first);
  REQUIRE(solved(kp::io::builtin_scenario("bug_trap"), "cell-backward").first);
  kp::io::Scenario blocked = kp::io::builtin_scenario("bug_trap");
  Eigen::VectorXd center = blocked.goal.center();
  center << 10.0, 14.0, 0.0;  // on the trap's wall
  blocked.goal = kp::Goal::box(center, *blocked.goal.tolerance(), blocked.goal.topology());
  const auto [exact, message] = solved(blocked, "cell-backward");
  REQUIRE_FALSE(exact);
  REQUIRE(message == "the centre of X_G is not valid: no root for the backward search");
  options.cells_per_axis = 16;  // (a coarse partition: exhausting it is the point)
  REQUIRE(solved(blocked, "cell-bidirectional").second == "cells exhausted");  // forward only: X_G is in the wall
}

TEST_CASE("Cell search refuses bad options and partitions too fine to number", "[cell]") {
  PlannerOptions options = cell_options();
  const auto run = [&](const std::string& name) {
    return kp::planners::plan_scenario(kp::io::builtin_scenario(name), "cell", options,
                                       [](const auto&, const auto&, const auto& r) { return r.exact; });
  };
  options.cells_per_axis = 0;
  REQUIRE_THROWS_WITH(run("bug_trap"), Contains("cell: cells_per_axis must lie in [1, 2^20], got 0"));
  options = cell_options();
  options.primitive_duration = 0.0;
  REQUIRE_THROWS_WITH(run("bug_trap"), Contains("cell: primitive_duration"));
  // The spacecraft's 13 coordinates at 64 cells each: 2^78 cells.
  options = cell_options();
  REQUIRE_THROWS_WITH(run("spacecraft_boxes"), Contains("cell: cells_per_axis^dim = 64^13 cells are too many"));
  // By name, on a scenario's own problem.
  options = cell_options();
  REQUIRE(run("narrow_corridor"));
}
