// Steering functions (exact BVP solvers from the curves of Section 15.3) and the planners that use
// them (Section 14.4.4): rrt-steer, prm-steer, rrt*-steer. The steering functions are checked by
// simulation (the maneuver reaches the target), by OMPL's independent Dubins and Reeds-Shepp
// distances, and by their action sets; every plan is re-simulated here with kinoplan::simulate and
// re-checked with the scenario's validity checker and the goal; RRT*'s costs are checked against
// a lower bound that holds for every path (the straight-line distance at the largest speed).
#include <catch2/catch.hpp>

#include <ompl/base/spaces/DubinsStateSpace.h>
#include <ompl/base/spaces/ReedsSheppStateSpace.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <variant>
#include <vector>

#include "kinoplan/core/errors.hpp"
#include "kinoplan/io/scenario.hpp"
#include "kinoplan/planners/plan.hpp"
#include "kinoplan/planners/steer.hpp"
#include "kinoplan/planners/steering.hpp"
#include "kinoplan/sim/integrators.hpp"
#include "kinoplan/sim/simulate.hpp"
#include "ompl_distance.hpp"
#include "planner_test_support.hpp"

namespace kp = kinoplan;
using kinoplan::planners::PlannerOptions;
using kp::curves::Pose;

namespace {

// Random pose pairs in [-extent, extent]^2 x (-pi, pi].
struct PosePairs {
  explicit PosePairs(std::uint64_t seed, double extent)
      : rng(seed), position(-extent, extent), angle(-kp::pi, kp::pi) {}
  Pose operator()() { return {position(rng), position(rng), angle(rng)}; }
  std::mt19937_64 rng;
  std::uniform_real_distribution<double> position, angle;
};

// Simulates the maneuver with RK4 at step h (kinoplan::simulate) and returns the final state.
template <class S, class Path>
typename S::State simulate_maneuver(const S& sys, const typename S::State& x0, const Path& m, double h) {
  kp::ActionTrajectoryOf<S> controls;
  m.append_to(controls);
  kp::RK4 rk4;
  return kp::simulate(sys, x0, controls, rk4, h).final_state();
}

template <class S, class Steering>
void check_steering(const S& sys, const Steering& steering, std::uint64_t seed, double extent, int pairs,
                    double& worst_gap) {
  PosePairs poses(seed, extent);
  for (int i = 0; i < pairs; ++i) {
    const Pose a = poses(), b = poses();
    const auto m = steering.steer(a, b);
    for (int k = 0; k < m.size; ++k) {
      REQUIRE(sys.action_set().contains(m.actions[static_cast<std::size_t>(k)], 0.0));
      REQUIRE(m.durations[static_cast<std::size_t>(k)] > 0.0);
    }
    // The cost is the duration of the maneuver.
    REQUIRE(m.duration() == Approx(steering.cost(a, b)).epsilon(1e-12).margin(1e-12));
    // h = 0.002: RK4's error on an arc of angle w h per step is ~ (w h)^5 / 2880, far below 1e-9.
    const Pose end = simulate_maneuver(sys, a, m, 0.002);
    const double gap = planner_test::manifold_gap(sys.topology(), end, b);
    worst_gap = std::max(worst_gap, gap);
    REQUIRE(gap <= 1e-9);
    if (steering.symmetric()) {
      const auto back = steering.reversed(m);
      REQUIRE(back.duration() == Approx(m.duration()).epsilon(1e-15));
      const Pose start = simulate_maneuver(sys, b, back, 0.002);
      REQUIRE(planner_test::manifold_gap(sys.topology(), start, a) <= 1e-9);
    }
  }
}

kp::systems::SimpleCar car(kp::systems::CarSpeeds speeds, double wheelbase, double max_steer, double speed) {
  return kp::systems::SimpleCar({wheelbase, max_steer, speeds, speed});
}

}  // namespace

TEST_CASE("steering: Dubins car maneuvers reach the target with the Dubins length (OMPL) as duration", "[steer]") {
  double worst = 0.0;
  for (const double speed : {1.0, 2.5}) {
    const auto sys = car(kp::systems::CarSpeeds::dubins, 1.0, 0.6, speed);
    const auto steering = kp::planners::make_steering(sys, "test");
    REQUIRE_FALSE(steering.symmetric());
    const double rho = 1.0 / std::tan(0.6);
    REQUIRE(steering.radius() == Approx(rho).epsilon(1e-15));
    check_steering(sys, steering, 11, 6.0, 300, worst);
    curve_test::OmplDistance<ompl::base::DubinsStateSpace> ompl(rho);
    PosePairs poses(12, 6.0);
    for (int i = 0; i < 2000; ++i) {
      const Pose a = poses(), b = poses();
      REQUIRE(steering.cost(a, b) * speed == Approx(ompl.distance(a, b)).epsilon(1e-9).margin(1e-9));
    }
  }
  INFO("worst end gap " << worst);
}

TEST_CASE("steering: Reeds-Shepp and continuous-speed cars reach the target and are never longer than OMPL's path",
          "[steer]") {
  double worst = 0.0;
  for (const auto speeds : {kp::systems::CarSpeeds::reeds_shepp, kp::systems::CarSpeeds::continuous}) {
    const auto sys = car(speeds, 2.6, 0.6, 1.0);  // the parallel_parking car
    const auto steering = kp::planners::make_steering(sys, "test");
    REQUIRE(steering.symmetric());
    const double rho = 2.6 / std::tan(0.6);
    check_steering(sys, steering, 21, 8.0, 300, worst);
    curve_test::OmplDistance<ompl::base::ReedsSheppStateSpace> ompl(rho);
    PosePairs poses(22, 8.0);
    for (int i = 0; i < 2000; ++i) {
      const Pose a = poses(), b = poses();
      const double ours = steering.cost(a, b);
      // OMPL's Reeds-Shepp misses some words, so ours may be shorter (test_reeds_shepp.cpp), never longer.
      REQUIRE(ours <= ompl.distance(a, b) + 1e-9 * rho);
      REQUIRE(ours >= std::hypot(b(0) - a(0), b(1) - a(1)) * (1 - 1e-12));  // |(x', y')| <= 1
      REQUIRE(ours == Approx(steering.cost(b, a)).epsilon(1e-12));          // symmetric
    }
  }
  INFO("worst end gap " << worst);
}

TEST_CASE("steering: differential drive maneuvers (Balkcom-Mason) reach the target at full wheel speed", "[steer]") {
  double worst = 0.0;
  // The narrow_corridor drive: r = 0.2, L = 1, |u| <= 5 (translation 1, spin 2 rad/s).
  const kp::systems::DifferentialDrive drive({0.2, 1.0, kp::systems::DriveForm::wheels, 5.0});
  const auto steering = kp::planners::make_steering(drive, "test");
  check_steering(drive, steering, 31, 5.0, 300, worst);
  PosePairs poses(32, 5.0);
  for (int i = 0; i < 1000; ++i) {
    const Pose a = poses(), b = poses();
    const double t = steering.cost(a, b);
    // Lower bounds: translation at most r w = 1, rotation at most 2 r w / L = 2.
    REQUIRE(t >= std::hypot(b(0) - a(0), b(1) - a(1)) * (1 - 1e-12));
    REQUIRE(t >= std::fabs(kp::wrap_angle(b(2) - a(2))) / 2.0 * (1 - 1e-12));
    // The time at wheel speed 5 is the time at wheel speed 1 over 5.
    REQUIRE(t == Approx(kp::curves::balkcom_mason_time(a, b, {0.2, 1.0}) / 5.0).epsilon(1e-14));
  }
  INFO("worst end gap " << worst);
}

TEST_CASE("steering: systems without an exact steering function are refused", "[steer]") {
  using Catch::Matchers::Contains;
  REQUIRE_THROWS_WITH(kp::planners::make_steering(car(kp::systems::CarSpeeds::tricycle, 1.0, 0.6, 1.0), "rrt-steer"),
                      Contains("rrt-steer: SimpleCar with tricycle speeds has no exact steering function"));
  REQUIRE_THROWS_AS(kp::planners::make_steering(
                        kp::systems::DifferentialDrive({1.0, 1.0, kp::systems::DriveForm::translate_rotate, 1.0}),
                        "prm-steer"),
                    kp::invalid_argument);
  // Higher-order chains: no steering function here.
  REQUIRE_THROWS_WITH(kp::planners::make_steering(kp::systems::IntegratorChain<>(3, 1, 1.0), "rrt-steer"),
                      Contains("rrt-steer: Integrators of order 3 has no exact steering function"));
  // A car with a trailer: the planners throw at run time, after compile-time dispatch.
  const kp::io::Scenario scenario = kp::io::builtin_scenario("parallel_parking_trailer");
  kp::io::visit_checker(scenario, [&](const auto& sys, const auto& checker) {
    using S = std::decay_t<decltype(sys)>;
    if constexpr (std::is_same_v<S, kp::systems::TrailerCar>) {
      const typename S::State x0 = scenario.start;
      PlannerOptions options;
      REQUIRE_THROWS_WITH(kp::planners::rrt_steer(sys, checker, x0, scenario.goal, scenario.bounds, options),
                          Contains("rrt-steer: TrailerCar has no exact steering function"));
      REQUIRE_THROWS_WITH(kp::planners::prm_steer(sys, checker, x0, scenario.goal, scenario.bounds, options),
                          Contains("prm-steer: TrailerCar has no exact steering function"));
      REQUIRE_THROWS_WITH(kp::planners::rrt_star_steer(sys, checker, x0, scenario.goal, scenario.bounds, options),
                          Contains("rrt*-steer: TrailerCar has no exact steering function"));
    } else {
      FAIL("parallel_parking_trailer is expected to be a TrailerCar scenario");
    }
  });
}

namespace {

// Independent minimum time of one double-integrator axis (|u| <= a) from (p0, v0) to (p1, v1):
// bang-bang with one switch at the peak speed v_m = sigma sqrt((v0^2 + v1^2) / 2 + sigma a dp).
double axis_minimum_time(double p0, double v0, double p1, double v1, double a) {
  double best = std::numeric_limits<double>::infinity();
  for (const double sigma : {1.0, -1.0}) {
    const double r = 0.5 * (v0 * v0 + v1 * v1) + sigma * a * (p1 - p0);
    if (r < 0.0) continue;
    const double vm = sigma * std::sqrt(r);
    const double t1 = (vm - v0) / (sigma * a), t2 = (vm - v1) / (sigma * a);
    if (t1 >= -1e-12 && t2 >= -1e-12) best = std::min(best, std::max(0.0, t1) + std::max(0.0, t2));
  }
  return best;
}

// Whether one axis can go from (p0, v0) to (p1, v1) in exactly time T: the positions reachable with
// the speed change dv lie between those of the two one-switch bang-bang controls.
bool axis_feasible(double p0, double v0, double p1, double v1, double a, double T) {
  const double dv = v1 - v0;
  if (std::fabs(dv) > a * T) return false;
  const double s = 0.5 * (T + dv / a), r = 0.5 * (T - dv / a);
  const double highest = a * (T * s - 0.5 * s * s - 0.5 * (T - s) * (T - s));
  const double lowest = a * (-(T * r - 0.5 * r * r) + 0.5 * (T - r) * (T - r));
  const double d = p1 - p0 - v0 * T;
  return d >= lowest - 1e-9 && d <= highest + 1e-9;
}

}  // namespace

TEST_CASE("steering: double integrator maneuvers are exact and time-optimal", "[steer]") {
  std::mt19937_64 rng(41);
  std::uniform_real_distribution<double> position(-5.0, 5.0), speed(-2.0, 2.0);
  for (const int dim : {1, 2, 3}) {
    for (const double a : {1.0, 0.4}) {
      const kp::systems::IntegratorChain<> chain(2, dim, a);
      const auto steering = kp::planners::make_steering(chain, "test");
      double worst = 0.0;
      for (int n = 0; n < 400; ++n) {
        Eigen::VectorXd x0(2 * dim), x1(2 * dim);
        for (int i = 0; i < dim; ++i) {
          x0(i) = position(rng), x1(i) = position(rng);
          // Some rest-to-rest and equal-speed queries: the degenerate cases m = 0.
          x0(dim + i) = n % 5 == 0 ? 0.0 : speed(rng);
          x1(dim + i) = n % 5 == 0 ? 0.0 : n % 7 == 0 ? x0(dim + i) : speed(rng);
        }
        const auto m = steering.steer(x0, x1);
        const double T = steering.cost(x0, x1);
        REQUIRE(m.duration() == Approx(T).epsilon(1e-12));
        for (int k = 0; k < m.size; ++k)
          REQUIRE(chain.action_set().contains(m.actions[static_cast<std::size_t>(k)], 0.0));
        REQUIRE(m.size <= 2 * dim + 1);
        // RK4 integrates piecewise-constant u on a double integrator exactly (degree-2 flow).
        const Eigen::VectorXd end = simulate_maneuver(chain, Eigen::VectorXd(x0), m, 0.05);
        worst = std::max(worst, (end - x1).cwiseAbs().maxCoeff());
        REQUIRE((end - x1).cwiseAbs().maxCoeff() <= 1e-9);
        // Optimal: no axis is faster than its own minimum, one axis alone is at its minimum,
        // and no shorter time on a fine grid is feasible for every axis.
        double slowest = 0.0;
        for (int i = 0; i < dim; ++i)
          slowest = std::max(slowest, axis_minimum_time(x0(i), x0(dim + i), x1(i), x1(dim + i), a));
        REQUIRE(T >= slowest * (1 - 1e-12) - 1e-12);
        if (dim == 1) REQUIRE(T == Approx(slowest).epsilon(1e-9).margin(1e-12));
        for (int g = 0; g < 200; ++g) {
          const double t = slowest + (T - slowest) * g / 200.0;
          if (t >= T * (1 - 1e-7)) break;
          bool all = true;
          for (int i = 0; i < dim; ++i) all = all && axis_feasible(x0(i), x0(dim + i), x1(i), x1(dim + i), a, t);
          REQUIRE_FALSE(all);
        }
      }
      INFO("worst end gap " << worst);
    }
  }
}

namespace {

enum class Planner { rrt, prm, rrt_star };

const char* name(Planner p) { return p == Planner::rrt ? "rrt-steer" : p == Planner::prm ? "prm-steer" : "rrt*-steer"; }

template <class S, class Checker>
kp::planners::PlanResult<S> run(Planner p, const S& sys, const Checker& checker, const kp::io::Scenario& scenario,
                                const PlannerOptions& options) {
  const typename S::State x0 = scenario.start;
  switch (p) {
    case Planner::rrt: return kp::planners::rrt_steer(sys, checker, x0, scenario.goal, scenario.bounds, options);
    case Planner::prm: return kp::planners::prm_steer(sys, checker, x0, scenario.goal, scenario.bounds, options);
    default: return kp::planners::rrt_star_steer(sys, checker, x0, scenario.goal, scenario.bounds, options);
  }
}

// The largest speed of the configuration point (x, y): v for the cars, r w for the drive.
template <class S>
double top_speed(const S& sys) {
  if constexpr (std::is_same_v<S, kp::systems::SimpleCar>) return sys.parameters().max_speed;
  else if constexpr (std::is_same_v<S, kp::systems::DifferentialDrive>)
    return sys.parameters().wheel_radius * sys.parameters().max_wheel_speed;
  else return std::numeric_limits<double>::infinity();
}

// A lower bound of the duration of any path from x0 into X_G: the straight-line distance from
// (x, y) to the goal box's (x, y) rectangle over the top speed.
double goal_lower_bound(const kp::io::Scenario& scenario, double speed) {
  const Eigen::VectorXd& c = scenario.goal.center();
  const Eigen::VectorXd& tol = *scenario.goal.tolerance();
  const double dx = std::max(0.0, std::fabs(scenario.start(0) - c(0)) - tol(0));
  const double dy = std::max(0.0, std::fabs(scenario.start(1) - c(1)) - tol(1));
  return std::hypot(dx, dy) / speed;
}

// The plan re-simulated here: valid, in X_G, the same final state as the result's, actions in U,
// cost = duration >= the lower bound.
template <class S, class Checker, class Result>
void check_steer_plan(const kp::io::Scenario& scenario, const S& sys, const Checker& checker, const Result& result,
                      double h) {
  REQUIRE(result.solved);
  REQUIRE(result.exact);
  const typename S::State x0 = scenario.start;
  for (const auto& segment : result.controls.segments()) {
    REQUIRE(sys.action_set().contains(segment.action));
    REQUIRE(segment.duration > 0.0);
  }
  kp::RK4 rk4;
  const auto trajectory = kp::simulate(sys, x0, result.controls, rk4, h);
  REQUIRE(checker.trajectory_valid(trajectory).valid);
  REQUIRE(scenario.goal.contains(trajectory.final_state()));
  REQUIRE(planner_test::manifold_gap(sys.topology(), trajectory.final_state(), result.trajectory.final_state()) == 0.0);
  REQUIRE(result.cost == Approx(result.controls.duration()).epsilon(1e-15));
  REQUIRE(result.cost >= goal_lower_bound(scenario, top_speed(sys)) * (1 - 1e-12));
  REQUIRE(!result.solutions.empty());
  REQUIRE(result.solutions.back().cost == result.cost);
}

template <class F>
void with_scenario(const std::string& spec, F&& f) {
  const kp::io::Scenario scenario = planner_test::scenario_named(spec);
  planner_test::with_checker(scenario, [&](const auto& sys, const auto& checker) { f(scenario, sys, checker); });
}

PlannerOptions options_for(std::uint64_t seed) {
  PlannerOptions o;
  o.seed = seed;
  o.time_limit = std::numeric_limits<double>::infinity();  // the iteration limit ends the runs (determinism)
  o.max_iterations = 4000;
  o.goal_bias = 0.05;
  o.stop_at_first_solution = true;
  return o;
}

}  // namespace

TEST_CASE("steer planners: solve bug_trap parallel_parking narrow_corridor empty and point_mass_polygons",
          "[steer][planner]") {
  const Planner planner = GENERATE(Planner::rrt, Planner::prm, Planner::rrt_star);
  const std::string spec = GENERATE(std::string("bug_trap"), std::string("parallel_parking"),
                                    std::string("narrow_corridor"), std::string("empty"),
                                    std::string("point_mass_polygons"));
  CAPTURE(name(planner), spec);
  with_scenario(spec, [&](const kp::io::Scenario& scenario, const auto& sys, const auto& checker) {
    const PlannerOptions options = options_for(1);
    const auto result = run(planner, sys, checker, scenario, options);
    CAPTURE(result.message, result.stats.iterations, result.stats.nodes);
    check_steer_plan(scenario, sys, checker, result, options.step);
    REQUIRE(result.message == "goal reached");
    // The exported tree: one parent per vertex, the root first.
    REQUIRE(result.tree.states.size() == result.stats.nodes);
    REQUIRE(result.tree.parents[0] == -1);
    // rrt-steer's vertices are the simulated ends of its edges (the same substeps as
    // kinoplan::simulate), so the re-simulated plan ends at its last vertex, the goal vertex, to
    // rounding (the two instantiations of the RK4 loop may contract floating point differently).
    if (planner == Planner::rrt)
      REQUIRE(planner_test::manifold_gap(sys.topology(), result.tree.states.back(), result.trajectory.final_state()) <=
              1e-12);
  });
}

TEST_CASE("steer planners: deterministic under the seed", "[steer][planner]") {
  const Planner planner = GENERATE(Planner::rrt, Planner::prm, Planner::rrt_star);
  CAPTURE(name(planner));
  with_scenario("parallel_parking", [&](const kp::io::Scenario& scenario, const auto& sys, const auto& checker) {
    PlannerOptions options = options_for(7);
    options.stop_at_first_solution = planner != Planner::rrt_star;
    options.max_iterations = 600;
    const auto a = run(planner, sys, checker, scenario, options);
    const auto b = run(planner, sys, checker, scenario, options);
    REQUIRE(a.stats.iterations == b.stats.iterations);
    REQUIRE(a.stats.nodes == b.stats.nodes);
    REQUIRE(a.solved == b.solved);
    REQUIRE(a.controls.size() == b.controls.size());
    for (std::size_t k = 0; k < a.controls.size(); ++k) {
      REQUIRE(a.controls.segments()[k].action == b.controls.segments()[k].action);
      REQUIRE(a.controls.segments()[k].duration == b.controls.segments()[k].duration);
    }
    REQUIRE(a.tree.states.size() == b.tree.states.size());
    for (std::size_t v = 0; v < a.tree.states.size(); ++v) REQUIRE(a.tree.states[v] == b.tree.states[v]);
  });
}

TEST_CASE("rrt*-steer: anytime costs decrease toward the optimum of the empty scenario", "[steer][planner]") {
  with_scenario("empty", [&](const kp::io::Scenario& scenario, const auto& sys, const auto& checker) {
    using S = std::decay_t<decltype(sys)>;
    if constexpr (std::is_same_v<S, kp::systems::SimpleCar>) {
      // X_G is a box around the centre, so the optimum is at most the Reeds-Shepp distance to the
      // centre (the empty world: nothing in the way), and at least the straight-line distance to
      // the box (|(x', y')| <= 1).
      const auto steering = kp::planners::make_steering(sys, "test");
      const Eigen::Vector3d x0 = scenario.start, centre = scenario.goal.center();
      const double to_centre = steering.cost(x0, centre);
      const double lower = goal_lower_bound(scenario, 1.0);
      // A finer estimate of the optimum from above: the least Reeds-Shepp distance over a grid of
      // the goal box (each grid point is a reachable goal state).
      double grid_best = to_centre;
      const Eigen::VectorXd& tol = *scenario.goal.tolerance();
      for (int i = -10; i <= 10; ++i)
        for (int j = -10; j <= 10; ++j)
          for (int k = -10; k <= 10; ++k) {
            const Eigen::Vector3d g = centre + Eigen::Vector3d(i * tol(0), j * tol(1), k * tol(2)) / 10.0;
            grid_best = std::min(grid_best, steering.cost(x0, g));
          }
      PlannerOptions options = options_for(3);
      options.stop_at_first_solution = false;
      options.max_iterations = 500;
      const auto early = run(Planner::rrt_star, sys, checker, scenario, options);
      options.max_iterations = 8000;
      const auto late = run(Planner::rrt_star, sys, checker, scenario, options);
      check_steer_plan(scenario, sys, checker, early, options.step);
      check_steer_plan(scenario, sys, checker, late, options.step);
      for (const auto* r : {&early, &late})
        for (std::size_t i = 1; i < r->solutions.size(); ++i) {
          REQUIRE(r->solutions[i].cost < r->solutions[i - 1].cost);
          REQUIRE(r->solutions[i].time >= r->solutions[i - 1].time);
        }
      // Every edge of the tree is an optimal curve between its ends (duration = Reeds-Shepp
      // distance), so every vertex's cost-to-come is at least its optimum, the Reeds-Shepp
      // distance from x_I (no obstacles).
      const auto& tree = late.tree;
      double mean_ratio = 0.0;
      for (std::size_t v = 1; v < tree.states.size(); ++v) {
        const auto p = static_cast<std::size_t>(tree.parents[v]);
        REQUIRE(tree.durations[v] == Approx(steering.cost(tree.states[p], tree.states[v])).epsilon(1e-9));
        double cost = 0.0;  // along the parents (a rewired vertex may have a younger parent)
        std::size_t depth = 0;
        for (int w = static_cast<int>(v); w > 0; w = tree.parents[static_cast<std::size_t>(w)]) {
          REQUIRE(++depth <= tree.states.size());  // no cycle
          cost += tree.durations[static_cast<std::size_t>(w)];
        }
        const double optimum = steering.cost(x0, tree.states[v]);
        REQUIRE(cost >= optimum * (1 - 1e-9));
        mean_ratio += cost / std::max(optimum, 1e-300) / static_cast<double>(tree.states.size() - 1);
      }
      const double own_optimum = steering.cost(x0, late.trajectory.final_state());
      INFO("lower " << lower << " grid optimum estimate " << grid_best << " to centre " << to_centre << " early "
                    << early.cost << " late " << late.cost << " optimum to its end " << own_optimum
                    << " mean cost / optimum over the tree " << mean_ratio);
      REQUIRE(late.cost >= lower);
      REQUIRE(late.cost >= own_optimum * (1 - 1e-9));
      REQUIRE(late.cost < early.cost);
      // Converges: within 2% of the grid estimate of the optimum, and the tree's costs within 2%
      // of the optima on average, after 8000 samples.
      REQUIRE(late.cost <= 1.02 * grid_best);
      REQUIRE(mean_ratio <= 1.02);
    } else {
      FAIL("empty is expected to be a SimpleCar scenario");
    }
  });
}

// Not a test: the measurements of the report (first-solution time and cost per planner and seed,
// RRT* cost against time). Run with `kinoplan_steer_tests "[.timing]" -s`.
TEST_CASE("steer planners: timings", "[.timing]") {
  for (const std::string spec : {"bug_trap", "parallel_parking", "narrow_corridor", "point_mass_polygons"})
    for (const Planner planner : {Planner::rrt, Planner::prm, Planner::rrt_star})
      for (const std::uint64_t seed : {1, 2, 3, 4, 5}) {
        with_scenario(spec, [&](const kp::io::Scenario& scenario, const auto& sys, const auto& checker) {
          PlannerOptions options = options_for(seed);
          options.max_iterations = 100000;
          options.time_limit = 10.0;
          const auto r = run(planner, sys, checker, scenario, options);
          std::printf("%-16s %-11s seed %llu: %s time %.3f s cost %.3f iterations %llu nodes %llu\n", spec.c_str(),
                      name(planner), static_cast<unsigned long long>(seed), r.exact ? "solved" : "FAILED",
                      r.solutions.empty() ? r.time : r.solutions.front().time, r.cost,
                      static_cast<unsigned long long>(r.stats.iterations),
                      static_cast<unsigned long long>(r.stats.nodes));
        });
      }
}

// Not a test: RRT*'s cost against time. Run with `kinoplan_steer_tests "[.anytime]" -s`.
TEST_CASE("rrt*-steer: cost against time", "[.anytime]") {
  for (const std::string spec : {"empty", "parallel_parking", "bug_trap"})
    with_scenario(spec, [&](const kp::io::Scenario& scenario, const auto& sys, const auto& checker) {
      PlannerOptions options = options_for(1);
      options.stop_at_first_solution = false;
      options.max_iterations = 1000000;
      options.time_limit = 10.0;
      const auto r = run(Planner::rrt_star, sys, checker, scenario, options);
      std::printf("rrt*-steer %s: %zu improvements, %llu iterations, %llu nodes\n", spec.c_str(), r.solutions.size(),
                  static_cast<unsigned long long>(r.stats.iterations), static_cast<unsigned long long>(r.stats.nodes));
      for (const auto& s : r.solutions) std::printf("  t %.3f s cost %.4f\n", s.time, s.cost);
    });
}

TEST_CASE("steer planners: by name through plan_scenario (instantiated for every scenario system)", "[steer]") {
  using Catch::Matchers::Contains;
  const auto& names = kp::planners::planner_names();
  for (const char* n : {"rrt-steer", "prm-steer", "rrt*-steer"})
    REQUIRE(std::find(names.begin(), names.end(), std::string(n)) != names.end());
  PlannerOptions options = options_for(5);
  const kp::io::Scenario bug_trap = kp::io::builtin_scenario("bug_trap");
  for (const char* n : {"rrt-steer", "prm-steer", "rrt*-steer"}) {
    CAPTURE(n);
    kp::planners::plan_scenario(bug_trap, n, options, [&](const auto& sys, const auto& checker, const auto& result) {
      using S = std::decay_t<decltype(sys)>;
      if constexpr (std::is_same_v<S, kp::systems::SimpleCar>)
        check_steer_plan(bug_trap, sys, checker, result, options.step);
      else
        FAIL("bug_trap is expected to be a SimpleCar scenario");
    });
  }
  const kp::io::Scenario trailer = kp::io::builtin_scenario("parallel_parking_trailer");
  REQUIRE_THROWS_WITH(kp::planners::plan_scenario(trailer, "rrt*-steer", options, [](const auto&...) {}),
                      Contains("rrt*-steer: TrailerCar has no exact steering function"));
}
