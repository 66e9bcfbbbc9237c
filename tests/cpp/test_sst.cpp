// The planners without steering of Sections 14.4.3-14.4.4 other than the RDT: SST (Li,
// Littlefield, Bekris 2016) and EST (control-based, as in OMPL). Every plan is re-simulated here
// with kinoplan::simulate and re-checked with the scenario's validity checker and Goal::contains
// (planner_test_support.hpp); SST's costs are compared with an analytic lower bound (the
// time-optimal bang-bang motion of a double integrator with bounded speed); its witness-set
// invariants and EST's density weighting are checked by brute force.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <memory>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "kinoplan/collision/world.hpp"
#include "kinoplan/core/goal.hpp"
#include "kinoplan/core/sampler.hpp"
#include "kinoplan/io/scenario.hpp"
#include "kinoplan/planners/est.hpp"
#include "kinoplan/planners/plan.hpp"
#include "kinoplan/planners/potential.hpp"
#include "kinoplan/planners/sst.hpp"
#include "planner_test_support.hpp"

using kinoplan::planners::PlannerOptions;
using namespace planner_test;

namespace {

struct RunSst {
  template <class... A>
  auto operator()(A&&... a) const {
    return kp::planners::sst(std::forward<A>(a)...);
  }
};
struct RunPotential {
  template <class... A>
  auto operator()(A&&... a) const {
    return kp::planners::potential(std::forward<A>(a)...);
  }
};
struct RunEst {
  template <class... A>
  auto operator()(A&&... a) const {
    return kp::planners::est(std::forward<A>(a)...);
  }
};

// Runs `planner` on a scenario and calls check(scenario, sys, checker, x0, result).
template <class Planner, class F>
void plan_on(Planner planner, const kp::io::Scenario& scenario, const PlannerOptions& options, F&& check) {
  with_checker(scenario, [&](const auto& sys, const auto& checker) {
    using S = std::decay_t<decltype(sys)>;
    const typename S::State x0 = scenario.start;
    const auto result = planner(sys, checker, x0, scenario.goal, scenario.bounds, options);
    check(scenario, sys, checker, x0, result);
  });
}

PlannerOptions test_options(std::uint64_t seed) {
  PlannerOptions options;
  options.seed = seed;
  // No time limit: the iteration limit decides (deterministic, and immune to a loaded machine:
  // the sanitizer build on a busy CI machine ran past 60 s).
  options.time_limit = std::numeric_limits<double>::infinity();
  options.max_iterations = 300000;
  options.goal_bias = 0.05;
  options.primitive_duration = 0.5;
  options.step = 0.05;
  return options;
}

// The point mass of point_mass_polygons (two double integrators, |u_i| <= 1, speeds |v_i| <= 2 by
// the state bounds) in an empty world.
kp::io::Scenario empty_point_mass() {
  kp::io::Scenario scenario = kp::io::builtin_scenario("point_mass_polygons");
  scenario.world = std::make_shared<kp::collision::World2D>();
  return scenario;
}

// Lower bound on the time of any motion of one double integrator x'' = u, |u| <= a, |x'| <= v,
// from rest at distance d (> the tolerance r) of a goal interval [c - r, c + r] to that interval
// with final speed at most w: at best it accelerates at a to the speed limit, cruises and brakes
// at a to speed w just as it enters the interval (the bang-bang time-optimal motion; arriving
// with a larger speed would only be faster, so w is the best final speed).
double bang_bang_time(double d, double r, double a, double v, double w) {
  const double distance = d - r;
  const double accelerate = v * v / (2.0 * a), brake = (v * v - w * w) / (2.0 * a);
  if (accelerate + brake <= distance) return v / a + (v - w) / a + (distance - accelerate - brake) / v;
  // Peak speed p < v: p^2 / (2a) + (p^2 - w^2) / (2a) = distance.
  const double p = std::sqrt(a * distance + 0.5 * w * w);
  return p / a + (p - w) / a;
}

template <class Result>
std::vector<std::pair<Eigen::VectorXd, double>> controls_of(const Result& result) {
  std::vector<std::pair<Eigen::VectorXd, double>> out;
  for (const auto& s : result.controls.segments()) out.emplace_back(Eigen::VectorXd(s.action), s.duration);
  out.emplace_back(Eigen::VectorXd::Constant(1, static_cast<double>(result.stats.nodes)),
                   static_cast<double>(result.stats.iterations));
  return out;
}

}  // namespace

TEST_CASE("SST solves the built-in scenarios and every plan re-simulates into the goal", "[sst]") {
  PlannerOptions options = test_options(1);
  options.stop_at_first_solution = true;
  for (const std::string name : {"empty", "forest", "point_mass_polygons", "bug_trap"}) {
    plan_on(RunSst{}, scenario_named(name), options,
            [&](const auto& scenario, const auto& sys, const auto& checker, const auto& x0, const auto& result) {
              INFO(name << ": " << result.message << ", " << result.stats.iterations << " iterations, "
                        << result.stats.nodes << " nodes, cost " << result.cost);
              REQUIRE(result.exact);
              REQUIRE(result.message == "goal reached");
              check_plan(scenario, sys, checker, x0, result, options.step);
              REQUIRE(result.solutions.size() == 1);
              REQUIRE(result.solutions.back().cost == result.cost);
              REQUIRE(result.stats.nodes == result.tree.states.size());
              check_tree_consistency(sys, x0, result, options.step);
              if (name == "bug_trap")  // the Dubins car never reverses
                for (const auto& segment : result.controls.segments()) REQUIRE(segment.action(0) >= 0.0);
            });
  }
}

TEST_CASE("SST improves its solution: costs decrease, each verified, the last is the plan", "[sst]") {
  PlannerOptions options = test_options(2);
  options.max_iterations = 40000;
  std::vector<kp::planners::SolutionRecord> reported;
  options.on_solution = [&](const kp::planners::SolutionRecord& r) { reported.push_back(r); };
  plan_on(RunSst{}, scenario_named("point_mass_polygons"), options,
          [&](const auto& scenario, const auto& sys, const auto& checker, const auto& x0, const auto& result) {
            INFO(result.solutions.size() << " solutions, cost " << result.cost);
            REQUIRE(result.message == "iteration limit");
            REQUIRE(result.exact);
            check_plan(scenario, sys, checker, x0, result, options.step);
            REQUIRE(result.solutions.size() >= 2);  // it did improve
            REQUIRE(reported.size() == result.solutions.size());
            for (std::size_t i = 0; i < reported.size(); ++i) {
              REQUIRE(reported[i].cost == result.solutions[i].cost);
              REQUIRE(reported[i].time == result.solutions[i].time);
            }
            for (std::size_t i = 1; i < result.solutions.size(); ++i) {
              REQUIRE(result.solutions[i].cost < result.solutions[i - 1].cost);
              REQUIRE(result.solutions[i].time >= result.solutions[i - 1].time);
            }
            REQUIRE(result.solutions.back().cost == result.cost);
            // The cost is the duration of the re-simulated plan.
            REQUIRE(result.cost == Approx(result.trajectory.times().back()).epsilon(1e-12));
            REQUIRE(result.cost == Approx(result.controls.duration()).epsilon(1e-15));
          });
}

TEST_CASE("SST's cost approaches the bang-bang lower bound of the point mass in an empty world", "[sst]") {
  const kp::io::Scenario scenario = empty_point_mass();
  // From (1.5, 1.5) at rest to the box of half-width 0.5 around (18.5, 18.5) with speeds at most
  // 0.5, |u_i| <= 1, |v_i| <= 2: both axes alike.
  const double bound = bang_bang_time(17.0, 0.5, 1.0, 2.0, 0.5);
  REQUIRE(bound == Approx(2.0 + 1.5 + 12.625 / 2.0).epsilon(1e-15));  // 9.8125
  // delta_BN and delta_s scaled to the 20 x 20 x 4 x 4 state box (OMPL's 0.2 and 0.1 leave almost
  // every node its own witness here: convergence is then RRT-like, see the report in sst.hpp).
  // delta_s must stay below the reach of one propagation from rest (0.5 s at |u| <= 1: 0.125 in
  // position, 0.5 in speed), or x_I's witness region swallows every child.
  PlannerOptions options = test_options(1);
  options.selection_radius = 1.0;
  options.pruning_radius = 0.5;
  options.max_iterations = 400000;
  plan_on(RunSst{}, scenario, options,
          [&](const auto& sc, const auto& sys, const auto& checker, const auto& x0, const auto& result) {
            INFO("cost " << result.cost << " after " << result.stats.iterations << " iterations, first "
                         << result.solutions.front().cost << ", bound " << bound);
            REQUIRE(result.exact);
            check_plan(sc, sys, checker, x0, result, options.step);
            for (const auto& s : result.solutions) REQUIRE(s.cost >= bound);
            // SST converges slowly with random controls: within a factor 1.5 of the bound after
            // 400000 iterations (about 3 s; seeds 1, 2, 3 give 13.4, 13.1, 12.75, from first
            // solutions of 29.2, 22.85, 28.5), and better than its first solution.
            REQUIRE(result.cost <= 1.5 * bound);
            REQUIRE(result.cost < result.solutions.front().cost);
          });
}

TEST_CASE("SST's car plans are never shorter than the straight line at full speed", "[sst]") {
  PlannerOptions options = test_options(4);
  options.max_iterations = 30000;
  plan_on(RunSst{}, scenario_named("empty"), options,
          [&](const auto& scenario, const auto& sys, const auto& checker, const auto& x0, const auto& result) {
            REQUIRE(result.exact);
            check_plan(scenario, sys, checker, x0, result, options.step);
            // |(x, y)'| <= max_speed = 1; the goal box is |x - 17|, |y - 17| <= 0.5 from (3, 3).
            const double bound = std::sqrt(2.0) * 13.5;
            for (const auto& s : result.solutions) REQUIRE(s.cost >= bound);
          });
}

TEST_CASE("SST keeps its witnesses delta_s apart, one active representative each", "[sst]") {
  // Under either combination of the metric (block_sum: OMPL's compound-space distance, which
  // differs from the L2 one on the car's (x, y) and theta blocks; the point mass's four
  // coordinates of equal weight make one block).
  const bool block_sum = GENERATE(false, true);
  const kp::io::Scenario scenario = scenario_named(block_sum ? "bug_trap" : "point_mass_polygons");
  PlannerOptions options = test_options(5);
  options.max_iterations = 20000;
  options.pruning_radius = 0.5;
  options.selection_radius = 1.0;
  options.block_sum_metric = block_sum;
  with_checker(scenario, [&](const auto& sys, const auto& checker) {
    using S = std::decay_t<decltype(sys)>;
    const typename S::State x0 = scenario.start;
    kp::planners::detail::SstRun<S, std::decay_t<decltype(checker)>> run(sys, checker, x0, scenario.goal,
                                                                         scenario.bounds, options);
    const auto result = run.run();
    const auto witnesses = run.witness_states();
    const auto reps = run.representative_states();
    const auto active = run.active_states();
    const kp::Topology topology = kp::planners::metric_topology(sys.topology(), options);
    REQUIRE(topology.combination() == (block_sum ? kp::MetricCombination::block_sum : kp::MetricCombination::euclidean));
    INFO(witnesses.size() << " witnesses, " << active.size() << " active, " << result.stats.nodes << " in the tree");
    REQUIRE(witnesses.size() > 100);
    REQUIRE(result.stats.iterations > result.stats.nodes);  // pruning happened
    double closest = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < witnesses.size(); ++i)
      for (std::size_t j = i + 1; j < witnesses.size(); ++j)
        closest = std::min(closest, topology.distance(witnesses[i], witnesses[j]));
    REQUIRE(closest > options.pruning_radius);
    // Each witness's representative lies within delta_s of it, and the representatives are exactly
    // the active nodes.
    REQUIRE(reps.size() == witnesses.size());
    REQUIRE(active.size() == witnesses.size());
    for (std::size_t i = 0; i < witnesses.size(); ++i) {
      REQUIRE(topology.distance(witnesses[i], reps[i]) <= options.pruning_radius);
      const bool is_active = std::any_of(active.begin(), active.end(), [&](const auto& a) { return a.first == reps[i]; });
      REQUIRE(is_active);
    }
    // Inactive leaves leave the tree: every leaf of the returned tree is active, except the
    // solution candidates in X_G that were not locally the best (kept, representing nothing).
    const auto& tree = result.tree;
    std::vector<int> children(tree.states.size(), 0);
    for (std::size_t v = 1; v < tree.states.size(); ++v) ++children[static_cast<std::size_t>(tree.parents[v])];
    for (std::size_t v = 0; v < tree.states.size(); ++v)
      if (children[v] == 0) {
        const bool leaf_active =
            std::any_of(active.begin(), active.end(), [&](const auto& a) { return a.first == tree.states[v]; });
        REQUIRE((leaf_active || scenario.goal.contains(tree.states[v])));
      }
    check_tree_consistency(sys, x0, result, options.step);
  });
}

TEST_CASE("SST keeps a better solution whose witness region has a cheaper representative outside X_G",
          "[sst]") {
  // X_G a box of half-width 0.2 around (18.5, 18.5) at rest, regions of delta_s = 0.5 around it:
  // a motion into X_G nearly always lands in a region whose cheaper representative lies outside
  // X_G. LOCALLY_BEST alone (Li et al.) would discard it; SST keeps it as a solution candidate,
  // and each improvement must be a verified, strictly cheaper plan that re-simulates into X_G.
  kp::io::Scenario scenario = empty_point_mass();
  scenario.goal = kp::Goal::box(scenario.goal.center(), Eigen::VectorXd::Constant(4, 0.2), scenario.goal.topology());
  PlannerOptions options = test_options(3);
  options.selection_radius = 1.0;
  options.pruning_radius = 0.5;
  options.max_iterations = 200000;
  with_checker(scenario, [&](const auto& sys, const auto& checker) {
    using S = std::decay_t<decltype(sys)>;
    const typename S::State x0 = scenario.start;
    kp::planners::detail::SstRun<S, std::decay_t<decltype(checker)>> run(sys, checker, x0, scenario.goal,
                                                                         scenario.bounds, options);
    const auto result = run.run();
    INFO(result.solutions.size() << " solutions, cost " << result.cost);
    REQUIRE(result.exact);
    check_plan(scenario, sys, checker, x0, result, options.step);
    for (std::size_t k = 1; k < result.solutions.size(); ++k)
      REQUIRE(result.solutions[k].cost < result.solutions[k - 1].cost);
    // At least one state of the tree in X_G represents no region: it was kept although not
    // locally the best.
    const auto reps = run.representative_states();
    std::size_t candidates = 0;
    for (const auto& x : result.tree.states)
      if (scenario.goal.contains(x) &&
          std::none_of(reps.begin(), reps.end(), [&](const auto& r) { return r == x; }))
        ++candidates;
    REQUIRE(candidates >= 1);
    check_tree_consistency(sys, x0, result, options.step);
  });
}

namespace {

// EST with random controls held for up to Delta t = 2 s (1 .. 40 steps of h): with the default
// 0.5 s its random walk needs ~10x more iterations on these scenarios (forest: unsolved after
// 650000 iterations), since every extension moves the car at most 0.5 m.
void est_solves(const std::string& name) {
  PlannerOptions options = test_options(1);
  options.primitive_duration = 2.0;
  plan_on(RunEst{}, scenario_named(name), options,
          [&](const auto& scenario, const auto& sys, const auto& checker, const auto& x0, const auto& result) {
            INFO(name << ": " << result.message << ", " << result.stats.iterations << " iterations, "
                      << result.stats.nodes << " nodes, cost " << result.cost);
            REQUIRE(result.exact);
            REQUIRE(result.message == "goal reached");
            check_plan(scenario, sys, checker, x0, result, options.step);
            REQUIRE(result.solutions.size() == 1);
            REQUIRE(result.stats.nodes == result.tree.states.size());
            // The tree check integrates from the root to every vertex: only for small trees.
            if (result.stats.nodes < 20000) check_tree_consistency(sys, x0, result, options.step);
            if (name == "bug_trap")
              for (const auto& segment : result.controls.segments()) REQUIRE(segment.action(0) >= 0.0);
          });
}

}  // namespace

TEST_CASE("EST solves the empty scenario, and the plan re-simulates into the goal", "[est]") { est_solves("empty"); }
TEST_CASE("EST solves the forest, and the plan re-simulates into the goal", "[est]") { est_solves("forest"); }
TEST_CASE("EST solves point_mass_polygons, and the plan re-simulates into the goal", "[est]") {
  est_solves("point_mass_polygons");
}
TEST_CASE("EST solves the bug trap, and the plan re-simulates into the goal", "[est]") { est_solves("bug_trap"); }

TEST_CASE("The potential field descends to the goal in open worlds, never below the time bounds", "[potential]") {
  // Goal::distance is a good potential without obstacles: the greedy descent of Section 14.4.4
  // needs no random walk there, and its plan's duration is close to the time-optimal bounds.
  const PlannerOptions options = test_options(1);
  plan_on(RunPotential{}, empty_point_mass(), options,
          [&](const auto& scenario, const auto& sys, const auto& checker, const auto& x0, const auto& result) {
            INFO(result.message << ", cost " << result.cost);
            REQUIRE(result.exact);
            check_plan(scenario, sys, checker, x0, result, options.step);
            check_tree_consistency(sys, x0, result, options.step);
            const double bound = bang_bang_time(17.0, 0.5, 1.0, 2.0, 0.5);
            REQUIRE(result.cost >= bound);
            REQUIRE(result.cost <= 1.1 * bound);  // measured 10.25
          });
  plan_on(RunPotential{}, scenario_named("empty"), options,
          [&](const auto& scenario, const auto& sys, const auto& checker, const auto& x0, const auto& result) {
            INFO(result.message << ", cost " << result.cost);
            REQUIRE(result.exact);
            check_plan(scenario, sys, checker, x0, result, options.step);
            check_tree_consistency(sys, x0, result, options.step);
            REQUIRE(result.cost >= std::sqrt(2.0) * 13.5);
          });
}

TEST_CASE("The potential field in clutter returns a valid plan toward the goal, deterministically",
          "[potential]") {
  // Among the bug trap's walls the potential (which ignores obstacles) has a deep local minimum;
  // the random walks and backtracking run until the iteration limit here. Whatever the plan, it
  // must re-simulate without violation.
  for (const std::string name : {"bug_trap", "point_mass_polygons"}) {
    PlannerOptions options = test_options(2);
    options.max_iterations = 20000;
    std::vector<std::pair<Eigen::VectorXd, double>> first;
    for (int repeat = 0; repeat < 2; ++repeat)
      plan_on(RunPotential{}, scenario_named(name), options,
              [&](const auto& scenario, const auto& sys, const auto& checker, const auto& x0, const auto& result) {
                INFO(name << ": " << result.message << ", goal distance " << result.goal_distance);
                if (result.solved) check_plan(scenario, sys, checker, x0, result, options.step);
                REQUIRE(result.goal_distance < scenario.goal.distance(x0));
                if (repeat == 0) first = controls_of(result);
                else REQUIRE(controls_of(result) == first);
              });
  }
}

TEST_CASE("SST and EST are deterministic for a seed and differ between seeds", "[sst][est]") {
  for (const std::string name : {"empty", "point_mass_polygons"}) {
    INFO(name);
    PlannerOptions options = test_options(0);
    options.max_iterations = 5000;
    auto run = [&](auto planner, std::uint64_t seed) {
      std::vector<std::pair<Eigen::VectorXd, double>> out;
      PlannerOptions o = options;
      o.seed = seed;
      plan_on(planner, scenario_named(name), o, [&](const auto&, const auto&, const auto&, const auto&,
                                                    const auto& result) {
        REQUIRE(result.solved);
        out = controls_of(result);
      });
      return out;
    };
    REQUIRE(run(RunSst{}, 11) == run(RunSst{}, 11));
    REQUIRE(run(RunSst{}, 11) != run(RunSst{}, 12));
    REQUIRE(run(RunEst{}, 11) == run(RunEst{}, 11));
    REQUIRE(run(RunEst{}, 11) != run(RunEst{}, 12));
  }
}

TEST_CASE("EST draws grid cells in proportion to their weights", "[est]") {
  // WeightedIndex against a brute-force scan of the prefix sums, through additions and updates.
  kp::planners::detail::WeightedIndex index;
  std::vector<double> weights;
  kp::RandomSampler<Eigen::Matrix<double, 1, 1>> rng(kp::Topology(1).set_real(0, 0.0, 1.0), 9);
  for (int n = 0; n < 300; ++n) {
    const double w = 1.0 / (1.0 + std::floor(10.0 * rng.uniform()));
    weights.push_back(w);
    index.add(w);
    if (n % 3 == 0) {
      const auto i = static_cast<std::size_t>(std::floor(rng.uniform() * static_cast<double>(weights.size())));
      weights[i] = 1.0 / (2.0 + static_cast<double>(n % 7));
      index.set(static_cast<int>(i), weights[i]);
    }
    double total = 0.0;
    for (const double x : weights) total += x;
    REQUIRE(index.total() == Approx(total).epsilon(1e-12));
    for (int k = 0; k < 20; ++k) {
      const double u = rng.uniform();
      // The brute-force index, away from the cell boundaries (where rounding may decide).
      double r = u * total, prefix = 0.0;
      std::size_t expected = 0;
      while (expected + 1 < weights.size() && prefix + weights[expected] <= r) prefix += weights[expected++];
      const double margin = std::min(r - prefix, prefix + weights[expected] - r);
      if (margin < 1e-9) continue;
      REQUIRE(index.sample(u) == static_cast<int>(expected));
    }
  }
}

TEST_CASE("EST's density grid projects onto the positions", "[est]") {
  const kp::io::Scenario scenario = scenario_named("point_mass_polygons");
  with_checker(scenario, [&](const auto& sys, const auto& checker) {
    using S = std::decay_t<decltype(sys)>;
    PlannerOptions options = test_options(0);
    options.max_iterations = 2000;
    options.density_cell_size = 2.0;
    kp::planners::detail::EstRun<S, std::decay_t<decltype(checker)>> run(
        sys, checker, typename S::State(scenario.start), scenario.goal, scenario.bounds, options);
    REQUIRE(run.projection() == std::vector<int>{0, 1});  // x, y of (x, y, vx, vy)
    typename S::State a = scenario.start, b = scenario.start;
    b(2) = 1.5;  // another speed, same position: same cell
    REQUIRE(run.cell_key(a) == run.cell_key(b));
    b(0) += 2.0;  // one cell over
    REQUIRE(run.cell_key(a) != run.cell_key(b));
    const auto result = run.run();
    const auto sizes = run.cell_sizes();
    int total = 0;
    for (const int m : sizes) total += m;
    REQUIRE(static_cast<std::uint64_t>(total) == result.stats.nodes);
  });
}

TEST_CASE("SST and EST refuse bad options with clear messages", "[sst][est]") {
  const kp::io::Scenario scenario = kp::io::builtin_scenario("empty");
  with_checker(scenario, [&](const auto& sys, const auto& checker) {
    using S = std::decay_t<decltype(sys)>;
    const typename S::State x0 = scenario.start;
    auto with = [](auto change) {
      PlannerOptions o;
      o.max_iterations = 10;
      change(o);
      return o;
    };
    using Catch::Matchers::Contains;
    const auto sst = [&](const PlannerOptions& o) {
      return kp::planners::sst(sys, checker, x0, scenario.goal, scenario.bounds, o);
    };
    const auto est = [&](const PlannerOptions& o) {
      return kp::planners::est(sys, checker, x0, scenario.goal, scenario.bounds, o);
    };
    REQUIRE_THROWS_WITH(sst(with([](auto& o) { o.selection_radius = 0.0; })),
                        Contains("sst: selection_radius must be positive and finite, got 0"));
    REQUIRE_THROWS_WITH(sst(with([](auto& o) { o.pruning_radius = -1.0; })), Contains("sst: pruning_radius"));
    REQUIRE_THROWS_WITH(sst(with([](auto& o) { o.pruning_radius = std::nan(""); })), Contains("sst: pruning_radius"));
    REQUIRE_THROWS_WITH(sst(with([](auto& o) {
                          o.selection_radius = std::numeric_limits<double>::infinity();
                        })),
                        Contains("sst: selection_radius"));
    REQUIRE_THROWS_WITH(sst(with([](auto& o) { o.time_limit = 0.0; })), Contains("sst: time_limit"));
    REQUIRE_THROWS_WITH(sst(with([](auto& o) { o.primitive_duration = 0.12; })), Contains("sst: primitive_duration"));
    REQUIRE_THROWS_WITH(est(with([](auto& o) { o.density_cell_size = -1.0; })),
                        Contains("est: density_cell_size must be finite and non-negative"));
    REQUIRE_THROWS_WITH(est(with([](auto& o) { o.max_iterations = 0; })), Contains("est: max_iterations"));
    if constexpr (std::is_same_v<S, kp::systems::SimpleCar>) {
      const PlannerOptions ok = with([](auto&) {});
      REQUIRE_THROWS_WITH(kp::planners::sst(sys, checker, typename S::State(-5.0, -5.0, 0.0), scenario.goal,
                                            scenario.bounds, ok),
                          Contains("sst: start is not valid"));
      REQUIRE_THROWS_WITH(kp::planners::est(sys, checker, typename S::State(1.0, std::nan(""), 0.0), scenario.goal,
                                            scenario.bounds, ok),
                          Contains("est: start must be finite"));
      const kp::Goal goal4 = kp::Goal::ball(Eigen::VectorXd::Zero(4), 1.0, kp::Topology(4));
      REQUIRE_THROWS_WITH(kp::planners::sst(sys, checker, x0, goal4, scenario.bounds, ok),
                          Contains("sst: goal has dimension 4, expected 3"));
    } else {
      FAIL("the empty scenario should have a SimpleCar");
    }
  });
}

TEST_CASE("plan() knows sst and est by name", "[sst][est]") {
  const auto& names = kp::planners::planner_names();
  for (const std::string name : {"sst", "est", "potential"}) {
    REQUIRE(std::find(names.begin(), names.end(), name) != names.end());
    PlannerOptions options = test_options(6);
    options.stop_at_first_solution = true;
    options.primitive_duration = 2.0;  // EST's random walk is slow with 0.5 s (est_solves)
    const kp::io::Scenario scenario = scenario_named("empty");
    with_checker(scenario, [&](const auto& sys, const auto& checker) {
      using S = std::decay_t<decltype(sys)>;
      const typename S::State x0 = scenario.start;
      const auto result = kp::planners::plan(name, sys, checker, x0, scenario.goal, scenario.bounds, options);
      INFO(name << ": " << result.message);
      REQUIRE(result.exact);
      check_plan(scenario, sys, checker, x0, result, options.step);
    });
  }
}

// Not run by default ("[.]"): measurements for the documentation.
//   kinoplan_sst_tests "[.measure]" -s
TEST_CASE("Measure: SST best cost against time", "[.measure]") {
  const char* only = std::getenv("SST_SCENARIO");
  for (const std::string name : {"point_mass_polygons", "point_mass_empty", "empty", "forest", "bug_trap"}) {
    if (only && name != only) continue;
    for (const std::uint64_t seed : {1, 2, 3}) {
      PlannerOptions options = test_options(seed);
      options.time_limit = 5.0;
      options.max_iterations = std::numeric_limits<std::uint64_t>::max();
      // Overrides for exploring the radii: SST_SELECTION, SST_PRUNING, SST_TIME.
      if (const char* v = std::getenv("SST_SELECTION")) options.selection_radius = std::atof(v);
      if (const char* v = std::getenv("SST_PRUNING")) options.pruning_radius = std::atof(v);
      if (const char* v = std::getenv("SST_TIME")) options.time_limit = std::atof(v);
      if (const char* v = std::getenv("SST_PRIMITIVE")) options.primitive_duration = std::atof(v);
      if (const char* v = std::getenv("SST_ITERATIONS")) options.max_iterations = std::strtoull(v, nullptr, 10);
      std::string line;
      options.on_solution = [&](const kp::planners::SolutionRecord& r) {
        line += " " + std::to_string(r.time).substr(0, 5) + "s:" + std::to_string(r.cost).substr(0, 5);
      };
      const kp::io::Scenario scenario = name == "point_mass_empty" ? empty_point_mass() : scenario_named(name);
      plan_on(RunSst{}, scenario, options, [&](const auto&, const auto&, const auto&, const auto&, const auto& result) {
        WARN(name << " seed " << seed << ": " << result.stats.iterations << " iterations, " << result.stats.nodes
                  << " nodes, best " << result.cost << " |" << line);
      });
    }
  }
}

TEST_CASE("Measure: EST time to a solution", "[.measure]") {
  const char* only = std::getenv("SST_SCENARIO");
  for (const std::string name : {"empty", "forest", "point_mass_polygons", "bug_trap"}) {
    if (only && name != only) continue;
    for (const std::uint64_t seed : {1, 2, 3}) {
      PlannerOptions options = test_options(seed);
      options.time_limit = 10.0;
      options.max_iterations = std::numeric_limits<std::uint64_t>::max();
      if (const char* v = std::getenv("EST_CELL")) options.density_cell_size = std::atof(v);
      if (const char* v = std::getenv("SST_PRIMITIVE")) options.primitive_duration = std::atof(v);
      if (const char* v = std::getenv("SST_TIME")) options.time_limit = std::atof(v);
      plan_on(RunEst{}, scenario_named(name), options, [&](const auto&, const auto&, const auto&, const auto&, const auto& result) {
        WARN(name << " seed " << seed << ": " << result.message << " " << result.time << " s, " << result.stats.iterations
                  << " iterations, " << result.stats.nodes << " nodes, cost " << result.cost << ", goal distance "
                  << result.goal_distance);
        double xmax = 0, ymax = 0;
        int in_box = 0, in_goal = 0;
        for (const auto& x : result.tree.states) { xmax = std::max(xmax, x(0)); ymax = std::max(ymax, x(1));
          if (std::abs(x(0) - 17) < 0.5 && std::abs(x(1) - 17) < 0.5) ++in_box;
          if (scenario_named(name).goal.contains(x)) ++in_goal; }
        WARN("in box " << in_box << " in goal " << in_goal << " rejected " << result.stats.rejected_solutions);
        WARN("xmax " << xmax << " ymax " << ymax << " final " << result.trajectory.final_state().transpose());
      });
    }
  }
}


TEST_CASE("Measure: potential", "[.measure]") {
  for (const std::string name : {"empty", "point_mass_empty", "point_mass_polygons", "forest", "bug_trap"}) {
    for (const std::uint64_t seed : {1, 2}) {
      PlannerOptions options = test_options(seed);
      options.time_limit = 3.0;
      options.max_iterations = std::numeric_limits<std::uint64_t>::max();
      const kp::io::Scenario scenario = name == "point_mass_empty" ? empty_point_mass() : scenario_named(name);
      plan_on(RunPotential{}, scenario, options, [&](const auto&, const auto&, const auto&, const auto&, const auto& result) {
        WARN(name << " seed " << seed << ": " << result.message << " " << result.time << " s, " << result.stats.iterations
                  << " iterations, cost " << result.cost << ", goal distance " << result.goal_distance);
      });
    }
  }
}
