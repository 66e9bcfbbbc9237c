// The double-integrator lattice of Section 14.4.1 (planners/lattice.hpp), checked against
// mathematics: its vertices against (14.23) and a brute-force enumeration of action sequences,
// its plan times against the analytic minimum time (bang-bang, Example 15.4) and against
// Dijkstra's, and every plan re-simulated and re-checked independently.
#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "kinoplan/collision/world.hpp"
#include "kinoplan/core/goal.hpp"
#include "kinoplan/io/scenario.hpp"
#include "kinoplan/planners/lattice.hpp"
#include "kinoplan/planners/plan.hpp"
#include "planner_test_support.hpp"

using kinoplan::planners::PlannerOptions;
using namespace planner_test;
using Catch::Matchers::Contains;

namespace {

using PointMass = kp::systems::IntegratorChain<2, 2>;

// The point mass of point_mass_polygons (|u_i| <= 1, speeds |v_i| <= 2 by the bounds) with the
// world emptied and the goal a box of half-widths `position` and `speed` around `center`.
kp::io::Scenario free_point_mass(const Eigen::Vector4d& center, double position, double speed) {
  kp::io::Scenario scenario = kp::io::builtin_scenario("point_mass_polygons");
  scenario.world = std::make_shared<kp::collision::World2D>();
  Eigen::VectorXd tolerance(4);
  tolerance << position, position, speed, speed;
  scenario.goal = kp::Goal::box(center, tolerance, scenario.goal.topology());
  return scenario;
}

PlannerOptions lattice_options(double dt, int search = 0) {
  PlannerOptions options;
  options.time_limit = 60.0;
  options.max_iterations = 5000000;
  options.primitive_duration = dt;
  options.step = dt / 4.0;
  options.lattice_search = search;
  options.max_refinements = 0;
  return options;
}

using Arm = kp::systems::TwoLinkArm;

PlannerOptions arm_lattice_options(double dt, int levels, int search = 0) {
  PlannerOptions options = lattice_options(dt, search);
  options.step = 0.02;
  options.lattice_action_levels = levels;
  return options;
}

template <class F>
void on_arm(const kp::io::Scenario& scenario, F&& f) {
  kp::io::visit_checker(scenario, [&](const auto& sys, const auto& checker) {
    using S = std::decay_t<decltype(sys)>;
    if constexpr (std::is_same_v<S, Arm>) f(sys, checker);
    else unsupported(scenario.name);
  });
}

// Whether the torques of the arc of constant acceleration a from x over [0, T] lie within
// [-max_torque + slack, max_torque - slack], sampled at 2001 times (plus the ends), with the
// arc written out here: q(t) = q + q' t + a t^2 / 2, q'(t) = q' + a t.
bool arm_arc_within(const Arm& arm, const Eigen::Vector4d& x, const Eigen::Vector2d& a, double T, double slack) {
  const double limit = arm.parameters().max_torque - slack;
  for (int k = 0; k <= 2000; ++k) {
    const double t = T * k / 2000.0;
    const Eigen::Vector2d q = x.head<2>() + x.tail<2>() * t + 0.5 * a * t * t, w = x.tail<2>() + a * t;
    if (arm.inverse_dynamics(q, w, a).cwiseAbs().maxCoeff() > limit) return false;
  }
  return true;
}

template <class F>
void on_point_mass(const kp::io::Scenario& scenario, F&& f) {
  with_checker(scenario, [&](const auto& sys, const auto& checker) {
    using S = std::decay_t<decltype(sys)>;
    if constexpr (std::is_same_v<S, PointMass>) f(sys, checker);
    else FAIL("the point-mass scenario should have the fixed-size point mass");
  });
}

// Minimum time of a rest-to-rest motion of one double integrator over distance d with |u| <= a,
// |v| <= v_max: accelerate, cruise at v_max if there is room, brake.
double rest_to_rest_time(double d, double a, double v_max) {
  d = std::abs(d);
  if (d >= v_max * v_max / a) return d / v_max + v_max / a;
  return 2.0 * std::sqrt(d / a);
}

// The triple integrator in the plane (q''' = u, |u_i| <= 1; Exercise 2) in the empty world of
// point_mass_polygons' robot: bounds [0, 20] on positions, |q'_i| <= 2, |q''_i| <= 2; from `start`
// (positions, at rest) to a box of half-widths `position` and `rate` (speed and acceleration).
kp::io::Scenario free_triple_integrator(const Eigen::Vector2d& start, const Eigen::Vector2d& goal, double position,
                                        double rate) {
  kp::io::Scenario scenario = kp::io::builtin_scenario("point_mass_polygons");
  scenario.world = std::make_shared<kp::collision::World2D>();
  scenario.system = kp::systems::IntegratorChain<>(3, 2, 1.0);
  scenario.start = Eigen::VectorXd::Zero(6);
  scenario.start.head(2) = start;
  Eigen::VectorXd center = Eigen::VectorXd::Zero(6), tolerance(6);
  center.head(2) = goal;
  tolerance << position, position, rate, rate, rate, rate;
  scenario.goal = kp::Goal::box(center, tolerance, kp::Topology(6));
  scenario.bounds.lower = Eigen::VectorXd(6);
  scenario.bounds.upper = Eigen::VectorXd(6);
  scenario.bounds.lower << 0.0, 0.0, -2.0, -2.0, -2.0, -2.0;
  scenario.bounds.upper << 20.0, 20.0, 2.0, 2.0, 2.0, 2.0;
  return scenario;
}

template <class F>
void on_chain(const kp::io::Scenario& scenario, F&& f) {
  with_checker(scenario, [&](const auto& sys, const auto& checker) {
    using S = std::decay_t<decltype(sys)>;
    if constexpr (std::is_same_v<S, kp::systems::IntegratorChain<>>) f(sys, checker);
    else FAIL("the triple integrator should be the dynamic-size chain");
  });
}

// Minimum time of a rest-to-rest motion of the triple integrator over distance d with |u| <= j
// and no bound on speed or acceleration (Pontryagin: bang-bang with two switches, u = +j, -j, +j
// for tau, 2 tau, tau; the motion covers 2 j tau^3).
double triple_rest_to_rest_time(double d, double j) { return 4.0 * std::cbrt(std::abs(d) / (2.0 * j)); }

}  // namespace

TEST_CASE("double_integrator_min_time is the bang-bang time of Example 15.4", "[lattice]") {
  // Rest to rest over d: 2 sqrt(d / a).
  REQUIRE(kp::planners::double_integrator_min_time(0.0, 0.0, 4.0, 0.0, 1.0) == Approx(4.0).epsilon(1e-14));
  REQUIRE(kp::planners::double_integrator_min_time(1.0, 0.0, -8.0, 0.0, 2.0) == Approx(2.0 * std::sqrt(4.5)));
  // Moving at v toward the origin with exactly the braking distance v^2 / (2a): time v / a.
  REQUIRE(kp::planners::double_integrator_min_time(-2.0, 2.0, 0.0, 0.0, 1.0) == Approx(2.0).epsilon(1e-14));
  // Against brute force: the least T over a fine grid of switch times of the two bang-bang
  // orders (u = +a then -a, or -a then +a) that reaches (q1, v1).
  const std::array<std::array<double, 4>, 5> cases = {{{0.3, -1.2, 2.0, 0.5}, {-1.0, 1.5, -3.0, -0.4},
                                                       {0.0, 0.0, 0.5, 1.0}, {2.0, 0.0, 0.0, -1.0},
                                                       {0.0, 2.0, 0.0, 2.0}}};
  for (const auto& c : cases) {
    const double a = 1.3, q0 = c[0], v0 = c[1], q1 = c[2], v1 = c[3];
    const double t = kp::planners::double_integrator_min_time(q0, v0, q1, v1, a);
    // Verify by construction: the switching time of the order the formula picks.
    double best = std::numeric_limits<double>::infinity();
    for (const double s : {1.0, -1.0}) {
      // u = s a for t1, then -s a for t2: v0 + s a (t1 - t2) = v1, position reaches q1.
      for (int k = 0; k <= 200000; ++k) {
        const double t1 = 1e-4 * k;
        const double t2 = t1 - (v1 - v0) / (s * a);
        if (t2 < 0.0) continue;
        const double vm = v0 + s * a * t1;
        const double q = q0 + v0 * t1 + 0.5 * s * a * t1 * t1 + vm * t2 - 0.5 * s * a * t2 * t2;
        if (std::abs(q - q1) < 2e-3) best = std::min(best, t1 + t2);
      }
    }
    INFO("case " << q0 << " " << v0 << " -> " << q1 << " " << v1);
    REQUIRE(t == Approx(best).margin(5e-3));
  }
}

TEST_CASE("double_integrator_time_to_box is the minimum time into the box", "[lattice]") {
  // Against brute force: double_integrator_min_time to 20001 points along each edge of the box
  // (a motion from outside enters through the boundary), no speed bound.
  const double a = 1.0, q_lo = 2.0, q_hi = 2.5, v_lo = -0.5, v_hi = 0.5;
  const double inf = std::numeric_limits<double>::infinity();
  const std::array<std::array<double, 2>, 7> starts = {
      {{0.0, 0.0}, {-3.0, 2.0}, {5.0, 1.0}, {1.0, -2.5}, {2.2, 1.5}, {2.2, -3.0}, {1.9, 3.0}}};
  for (const auto& x : starts) {
    const double bound = kp::planners::double_integrator_time_to_box(x[0], x[1], q_lo, q_hi, v_lo, v_hi, a, inf);
    double brute = inf;
    for (int k = 0; k <= 20000; ++k) {
      const double s = k / 20000.0;
      const double q1 = q_lo + s * (q_hi - q_lo), v1 = v_lo + s * (v_hi - v_lo);
      for (const auto& [qt, vt] : std::array<std::pair<double, double>, 4>{
               {{q1, v_lo}, {q1, v_hi}, {q_lo, v1}, {q_hi, v1}}})
        brute = std::min(brute, kp::planners::double_integrator_min_time(x[0], x[1], qt, vt, a));
    }
    INFO("from " << x[0] << ", " << x[1] << ": " << bound << " against " << brute);
    REQUIRE(bound <= brute + 1e-12);
    REQUIRE(bound >= brute - 1e-3);
  }
  // Inside the box: 0. A free speed: the time to reach the position interval at full
  // acceleration with any final speed, (sqrt(s^2 + 2 a d) - s) / a; and d / v_max with a bound.
  REQUIRE(kp::planners::double_integrator_time_to_box(2.2, 0.1, q_lo, q_hi, v_lo, v_hi, a, 2.0) == 0.0);
  REQUIRE(kp::planners::double_integrator_time_to_box(0.0, 1.0, q_lo, q_hi, -inf, inf, a, inf) ==
          Approx(std::sqrt(1.0 + 4.0) - 1.0).epsilon(1e-14));
  REQUIRE(kp::planners::double_integrator_time_to_box(0.0, 0.0, 20.0, 21.0, -inf, inf, a, 2.0) == Approx(10.0));
}

TEST_CASE("The lattice's vertices are those of (14.23) and of brute-force action sequences", "[lattice]") {
  // From x_I = (1.5, 1.5) at rest, breadth-first: 1 expansion (the root) then the 8 vertices of
  // stage 1 make the vertices of stages 0-2. Brute force: every sequence of at most two actions
  // of U_d = {-1, 0, 1}^2, integrated with (14.21)-(14.22) written out here.
  const double dt = 0.5;
  const kp::io::Scenario scenario = free_point_mass(Eigen::Vector4d(18.5, 18.5, 0.0, 0.0), 0.1, 0.1);
  PlannerOptions options = lattice_options(dt, 2);
  options.max_iterations = 9;
  on_point_mass(scenario, [&](const auto& sys, const auto& checker) {
    kp::planners::detail::LatticeRun<PointMass, std::decay_t<decltype(checker)>> run(
        sys, checker, PointMass::State(scenario.start), scenario.goal, scenario.bounds, options);
    const auto result = run.run();
    REQUIRE(result.message == "iteration limit");
    const auto vertices = run.lattice_states();
    std::set<std::array<double, 4>> found;
    for (const auto& [x, index] : vertices) {
      // (14.23): q = q_1 + p (dt)^2 / 2, q' = w dt with integers p, w, and p = w mod 2 (each
      // action adds 2 w + s to p and s to w).
      for (int i = 0; i < 2; ++i) {
        REQUIRE(x(i) == scenario.start(i) + index(i) * 0.5 * dt * dt);
        REQUIRE(x(2 + i) == index(2 + i) * dt);
        REQUIRE((index(i) - index(2 + i)) % 2 == 0);
      }
      found.insert({x(0), x(1), x(2), x(3)});
    }
    REQUIRE(found.size() == vertices.size());  // no vertex twice
    std::set<std::array<double, 4>> expected;
    const auto step = [&](std::array<double, 4> x, int sx, int sy) {
      const std::array<int, 2> s = {sx, sy};
      for (int i = 0; i < 2; ++i) {
        x[static_cast<std::size_t>(i)] += x[static_cast<std::size_t>(2 + i)] * dt + 0.5 * s[static_cast<std::size_t>(i)] * dt * dt;
        x[static_cast<std::size_t>(2 + i)] += s[static_cast<std::size_t>(i)] * dt;
      }
      return x;
    };
    const std::array<double, 4> x1 = {1.5, 1.5, 0.0, 0.0};
    expected.insert(x1);
    for (int a = -1; a <= 1; ++a)
      for (int b = -1; b <= 1; ++b) {
        const auto y = step(x1, a, b);
        expected.insert(y);
        for (int c = -1; c <= 1; ++c)
          for (int d = -1; d <= 1; ++d) expected.insert(step(y, c, d));
      }
    REQUIRE(found == expected);
    // Per axis the sequences of two actions reach (p, w) in {(0, 0), (1, 1), (2, 0), (3, 1),
    // (4, 2)} and their mirror images, stages 0 and 1 included: 9 per axis, 81 in the plane.
    REQUIRE(expected.size() == 81);
  });
}

TEST_CASE("In free space the lattice's plan time approaches the minimum time as Delta t shrinks", "[lattice]") {
  // From (1.5, 1.5) at rest to (9.3, 5.1) at rest (goal box: 0.01 in position and speed, so the
  // last edge is the connection to the centre). The minimum time is the larger of the two axes'
  // rest-to-rest times (the shorter axis can always take longer): 7.8 at a = 1, v_max = 2 takes
  // 7.8 / 2 + 2 = 5.9 s.
  const kp::io::Scenario scenario = free_point_mass(Eigen::Vector4d(9.3, 5.1, 0.0, 0.0), 0.01, 0.01);
  const double optimum = std::max(rest_to_rest_time(7.8, 1.0, 2.0), rest_to_rest_time(3.6, 1.0, 2.0));
  REQUIRE(optimum == Approx(5.9).epsilon(1e-14));
  std::vector<double> times;
  on_point_mass(scenario, [&](const auto& sys, const auto& checker) {
    for (const double dt : {1.0, 0.5, 0.25}) {
      const PlannerOptions options = lattice_options(dt);
      const auto result = kp::planners::lattice(sys, checker, PointMass::State(scenario.start), scenario.goal,
                                                scenario.bounds, options);
      INFO("Delta t " << dt << ": " << result.message << ", cost " << result.cost << ", "
                      << result.stats.iterations << " expansions");
      REQUIRE(result.exact);
      check_plan(scenario, sys, checker, PointMass::State(scenario.start), result, options.step, false);
      // Never faster than the optimum into the box (which is at most its speed tolerance of
      // time below the optimum to the centre).
      REQUIRE(result.cost >= optimum - 0.02);
      // And slower by at most 3 Delta t: the lattice follows the x axis's bang-bang profile
      // (accelerating for 2 / Delta t stages, cruising, braking; the y axis has time to spare)
      // up to one cruising stage of rounding, then at most 2 Delta t of connection.
      REQUIRE(result.cost - optimum <= 3.0 * dt + 1e-9);
      times.push_back(result.cost);
      WARN("lattice, Delta t = " << dt << ": plan time " << result.cost << ", ratio to the minimum "
                                 << result.cost / optimum << ", " << result.stats.iterations << " expansions");
    }
  });
  // Each halving of Delta t keeps the coarser lattice's vertices (14.23: the unit ½ a dt^2 is
  // divided by 4 and the speed unit by 2), so the plan time never grows; and it converges.
  REQUIRE(times[1] <= times[0] + 1e-9);
  REQUIRE(times[2] <= times[1] + 1e-9);
}

TEST_CASE("The lattice's A-star returns Dijkstra's plan time, and breadth-first is never faster", "[lattice]") {
  const kp::io::Scenario scenario = kp::io::builtin_scenario("point_mass_polygons");
  on_point_mass(scenario, [&](const auto& sys, const auto& checker) {
    std::array<double, 3> cost{};
    std::array<std::uint64_t, 3> expansions{};
    for (int search = 0; search < 3; ++search) {
      const PlannerOptions options = lattice_options(0.5, search);
      const auto result = kp::planners::lattice(sys, checker, PointMass::State(scenario.start), scenario.goal,
                                                scenario.bounds, options);
      INFO("search " << search << ": " << result.message << ", cost " << result.cost);
      REQUIRE(result.exact);
      check_plan(scenario, sys, checker, PointMass::State(scenario.start), result, options.step);
      cost[static_cast<std::size_t>(search)] = result.cost;
      expansions[static_cast<std::size_t>(search)] = result.stats.iterations;
      WARN("point_mass_polygons, Delta t 0.5, search " << search << ": plan time " << result.cost << ", "
                                                      << result.stats.iterations << " expansions, "
                                                      << result.stats.nodes << " vertices, " << result.time << " s");
    }
    REQUIRE(cost[0] == Approx(cost[1]).epsilon(1e-12));
    REQUIRE(cost[2] >= cost[1] - 1e-12);
    REQUIRE(expansions[0] < expansions[1]);  // the heuristic prunes
  });
}

TEST_CASE("The lattice joins a moving start to the lattice and is deterministic", "[lattice]") {
  kp::io::Scenario scenario = kp::io::builtin_scenario("point_mass_polygons");
  scenario.start << 1.5, 1.5, 0.37, -0.21;
  on_point_mass(scenario, [&](const auto& sys, const auto& checker) {
    const PlannerOptions options = lattice_options(0.5);
    const auto a = kp::planners::lattice(sys, checker, PointMass::State(scenario.start), scenario.goal,
                                         scenario.bounds, options);
    const auto b = kp::planners::lattice(sys, checker, PointMass::State(scenario.start), scenario.goal,
                                         scenario.bounds, options);
    REQUIRE(a.exact);
    check_plan(scenario, sys, checker, PointMass::State(scenario.start), a, options.step, false);
    REQUIRE(a.cost == b.cost);
    REQUIRE(a.controls.segments().size() == b.controls.segments().size());
    // The first edge is the two-piece connection: two halves of Delta t or 2 Delta t.
    const auto& first = a.controls.segments().front();
    REQUIRE((first.duration == Approx(0.25) || first.duration == Approx(0.5)));
  });
}

TEST_CASE("The lattice refines Delta t until it passes a gap the first resolution misses", "[lattice]") {
  // A wall across the world at y = 10 with a gap of 0.9 m for a disc of radius 0.3: passing
  // needs the centre within 0.15 of x = 10 while it crosses the 1 m band, at |y'| <= 2. From x = 9
  // the coarse lattice (Delta t = 2: positions 9 + 2 p, speeds 0 or +-2) has no such motion (its
  // slowest arcs through x = 10 spend 0.22 s in the window); with Delta t = 1, x = 10 is a
  // lattice position.
  kp::io::Scenario scenario = free_point_mass(Eigen::Vector4d(10.0, 17.0, 0.0, 0.0), 0.5, 0.5);
  auto world = std::make_shared<kp::collision::World2D>();
  world->add_box(Eigen::Vector2d(4.775, 10.0), Eigen::Vector2d(9.55, 0.4), 0.0);
  world->add_box(Eigen::Vector2d(15.225, 10.0), Eigen::Vector2d(9.55, 0.4), 0.0);
  scenario.world = world;
  scenario.start << 9.0, 3.0, 0.0, 0.0;
  on_point_mass(scenario, [&](const auto& sys, const auto& checker) {
    PlannerOptions options = lattice_options(2.0);
    const auto coarse = kp::planners::lattice(sys, checker, PointMass::State(scenario.start), scenario.goal,
                                              scenario.bounds, options);
    REQUIRE(coarse.message == "lattice exhausted");
    REQUIRE_FALSE(coarse.exact);
    options.max_refinements = 4;
    const auto refined = kp::planners::lattice(sys, checker, PointMass::State(scenario.start), scenario.goal,
                                               scenario.bounds, options);
    INFO(refined.message << ", cost " << refined.cost);
    REQUIRE(refined.exact);
    check_plan(scenario, sys, checker, PointMass::State(scenario.start), refined, options.step, false);
  });
}

TEST_CASE("The triple-integrator lattice's vertices are those of (14.23') and of brute-force action sequences",
          "[lattice]") {
  // Exercise 2: from rest, derivative j of an axis is c_j a dt^(3-j) / (3-j)! with integer c_j.
  // Breadth-first: the root's expansion then the 8 vertices of stage 1 make the vertices of
  // stages 0-2; brute force: every sequence of at most two actions of {-1, 0, 1}^2, integrated
  // by Taylor's formula written out here.
  const double dt = 0.5;
  const kp::io::Scenario scenario =
      free_triple_integrator(Eigen::Vector2d(9.0, 9.0), Eigen::Vector2d(18.0, 18.0), 0.1, 0.1);
  PlannerOptions options = lattice_options(dt, 2);
  options.max_iterations = 9;
  on_chain(scenario, [&](const auto& sys, const auto& checker) {
    using Chain = std::decay_t<decltype(sys)>;
    kp::planners::detail::LatticeRun<Chain, std::decay_t<decltype(checker)>> run(
        sys, checker, typename Chain::State(scenario.start), scenario.goal, scenario.bounds, options);
    const auto result = run.run();
    REQUIRE(result.message == "iteration limit");
    const std::array<double, 3> unit = {dt * dt * dt / 6.0, dt * dt / 2.0, dt};
    // Compared on a grid of 1e-9 (the unit dt^3 / 6 is not a binary fraction: the two ways of
    // computing a state round differently).
    const auto grid = [](const auto& x) {
      std::vector<long long> k;
      for (int c = 0; c < 6; ++c) k.push_back(std::llround(x[c] * 1e9));
      return k;
    };
    std::set<std::vector<long long>> found;
    const auto vertices = run.lattice_states();
    for (const auto& [x, index] : vertices) {
      for (int i = 0; i < 2; ++i)
        for (int j = 0; j < 3; ++j)
          REQUIRE(x(2 * j + i) == (j == 0 ? scenario.start(i) : 0.0) + index(2 * j + i) * unit[static_cast<std::size_t>(j)]);
      found.insert(grid(x));
    }
    REQUIRE(found.size() == vertices.size());
    const auto step = [&](std::vector<double> x, int sx, int sy) {
      const std::array<int, 2> s = {sx, sy};
      for (int i = 0; i < 2; ++i) {
        const double q = x[static_cast<std::size_t>(i)], v = x[static_cast<std::size_t>(2 + i)],
                     a = x[static_cast<std::size_t>(4 + i)], u = s[static_cast<std::size_t>(i)];
        x[static_cast<std::size_t>(i)] = q + v * dt + a * dt * dt / 2.0 + u * dt * dt * dt / 6.0;
        x[static_cast<std::size_t>(2 + i)] = v + a * dt + u * dt * dt / 2.0;
        x[static_cast<std::size_t>(4 + i)] = a + u * dt;
      }
      return x;
    };
    std::set<std::vector<long long>> expected;
    const std::vector<double> x1 = {9.0, 9.0, 0.0, 0.0, 0.0, 0.0};
    expected.insert(grid(x1));
    for (int a = -1; a <= 1; ++a)
      for (int b = -1; b <= 1; ++b) {
        const auto y = step(x1, a, b);
        expected.insert(grid(y));
        for (int c = -1; c <= 1; ++c)
          for (int d = -1; d <= 1; ++d) expected.insert(grid(step(y, c, d)));
      }
    // Per axis, (c_0, c_1, c_2) -> (c_0 + 3 c_1 + 3 c_2 + s, c_1 + 2 c_2 + s, c_2 + s): two
    // actions from 0 reach 9 distinct triples (no two sequences coincide: c_2 = s_1 + s_2 and
    // c_1 = 3 s_1 + s_2 determine them), 81 in the plane, the root and stage 1 among them.
    REQUIRE(expected.size() == 81);
    REQUIRE(found == expected);
  });
}

TEST_CASE("The triple-integrator lattice's plan time approaches the minimum time as Delta t shrinks", "[lattice]") {
  // From (2, 2) at rest to (6, 2) at rest along x; the y axis is held by its bounds (|y'| and
  // |y''| bounded by 0), so the search is that of one triple integrator. 4 m with |u| <= 1 take
  // 4 (4 / 2)^(1/3) = 5.04 s, with peak acceleration tau = 1.26 and peak speed tau^2 = 1.59
  // inside the bounds (2 and 2), so the unbounded bang-bang time is the minimum. The goal box
  // (0.02 in position, speed and acceleration) lets a plan arrive a little early: braking from
  // 0.02 m/s and 0.02 m/s^2 takes well under 0.1 s.
  kp::io::Scenario scenario =
      free_triple_integrator(Eigen::Vector2d(2.0, 2.0), Eigen::Vector2d(6.0, 2.0), 0.02, 0.02);
  for (const int pinned : {3, 5}) scenario.bounds.lower(pinned) = scenario.bounds.upper(pinned) = 0.0;
  const double optimum = triple_rest_to_rest_time(4.0, 1.0);
  REQUIRE(optimum == Approx(4.0 * std::cbrt(2.0)).epsilon(1e-14));
  std::vector<double> ratios;
  on_chain(scenario, [&](const auto& sys, const auto& checker) {
    using Chain = std::decay_t<decltype(sys)>;
    for (const double dt : {1.0, 0.5, 0.25}) {
      const PlannerOptions options = lattice_options(dt);
      const auto result =
          kp::planners::lattice(sys, checker, typename Chain::State(scenario.start), scenario.goal, scenario.bounds, options);
      INFO("Delta t " << dt << ": " << result.message << ", cost " << result.cost << ", "
                      << result.stats.iterations << " expansions");
      REQUIRE(result.exact);
      check_plan(scenario, sys, checker, typename Chain::State(scenario.start), result, options.step, false);
      // Never faster than the optimum into the box: within the box's tolerance of the
      // optimum to its centre (a generous 0.1 s: braking the last 0.02 of 4 m and 0.02 m/s).
      REQUIRE(result.cost >= optimum - 0.1);
      ratios.push_back(result.cost / optimum);
      WARN("triple-integrator lattice, Delta t = " << dt << ": plan time " << result.cost << ", ratio to the minimum "
                                                   << result.cost / optimum << ", " << result.stats.iterations
                                                   << " expansions, " << result.stats.nodes << " vertices, "
                                                   << result.time << " s");
    }
  });
  // Halving Delta t keeps the coarser lattice (its units divide by 8, 4, 2 and two fine steps of
  // one action are one coarse step): the ratio falls toward 1.
  REQUIRE(ratios[2] < ratios[0]);
  REQUIRE(ratios[2] <= ratios[1] + 1e-9);
}

TEST_CASE("The speed-adaptive lattice keeps its vertices exact and its edges near one length", "[lattice]") {
  // Implementation 10 on the point mass: M = 4 subdivisions of Delta t = 1. Every vertex lies on
  // the fine lattice of delta = 1/4 ((14.23) with delta), every lattice edge lasts a whole number
  // of deltas, and its length (measured on its closed-form arc, sampled at 1/64 of its duration)
  // stays within the target: the length bound of a full step at one speed unit, 1.5 |a| dt^2
  // (|a| = sqrt 2). The uniform lattice of Delta t = 1 on the same query has edges up to
  // 2.83 + 0.71 = 3.5 m (|q'| up to 2 sqrt 2), twice as long.
  const kp::io::Scenario scenario = kp::io::builtin_scenario("point_mass_polygons");
  const double dt = 1.0, delta = 0.25, target = 1.5 * std::sqrt(2.0) * dt * dt;
  // The goal connections (two pieces) end at the goal's centre; the start is at rest, on the
  // lattice. Every other edge is a lattice edge of one piece.
  const auto is_connection = [&](const auto& x) { return (x - scenario.goal.center()).isZero(0.0); };
  const auto longest_edge = [&](const auto& tree, double& shortest) {
    double longest = 0.0;
    shortest = std::numeric_limits<double>::infinity();
    for (std::size_t v = 1; v < tree.states.size(); ++v) {
      if (is_connection(tree.states[v])) continue;
      const auto& from = tree.states[static_cast<std::size_t>(tree.parents[v])];
      const auto& u = tree.actions[v];
      const double T = tree.durations[v];
      double length = 0.0;
      Eigen::Vector2d previous = from.head(2);
      for (int k = 1; k <= 64; ++k) {
        const double t = T * k / 64.0;
        const Eigen::Vector2d q = from.head(2) + from.tail(2) * t + 0.5 * u * t * t;
        length += (q - previous).norm();
        previous = q;
      }
      longest = std::max(longest, length);
      shortest = std::min(shortest, length);
    }
    return longest;
  };
  on_point_mass(scenario, [&](const auto& sys, const auto& checker) {
    PlannerOptions options = lattice_options(dt);
    options.step = 0.125;
    options.lattice_subdivisions = 4;
    kp::planners::detail::LatticeRun<PointMass, std::decay_t<decltype(checker)>> run(
        sys, checker, PointMass::State(scenario.start), scenario.goal, scenario.bounds, options);
    const auto adaptive = run.run();
    INFO(adaptive.message << ", cost " << adaptive.cost);
    REQUIRE(adaptive.exact);
    check_plan(scenario, sys, checker, PointMass::State(scenario.start), adaptive, options.step, false);
    REQUIRE(run.fine_step() == delta);
    for (const auto& [x, index] : run.lattice_states())
      for (int i = 0; i < 2; ++i) {
        REQUIRE(x(i) == scenario.start(i) + index(i) * 0.5 * delta * delta);
        REQUIRE(x(2 + i) == index(2 + i) * delta);
      }
    // Every lattice edge lasts m delta, m in [1, 4].
    const auto& tree = adaptive.tree;
    std::set<int> multiples;
    for (std::size_t v = 1; v < tree.states.size(); ++v) {
      if (is_connection(tree.states[v])) continue;
      const double m = tree.durations[v] / delta;
      REQUIRE(std::abs(m - std::round(m)) < 1e-12);
      REQUIRE((std::round(m) >= 1.0 && std::round(m) <= 4.0));
      multiples.insert(static_cast<int>(std::round(m)));
    }
    // Full steps at low speed; at the top speed 2 sqrt 2, m = 3 gives 2.12 + 0.40 > target and
    // m = 2 gives 1.41 + 0.18: half steps.
    REQUIRE(multiples == std::set<int>{2, 3, 4});
    double shortest_adaptive = 0.0, shortest_uniform = 0.0;
    const double adaptive_longest = longest_edge(tree, shortest_adaptive);
    options.lattice_subdivisions = 1;
    const auto uniform =
        kp::planners::lattice(sys, checker, PointMass::State(scenario.start), scenario.goal, scenario.bounds, options);
    REQUIRE(uniform.exact);
    const double uniform_longest = longest_edge(uniform.tree, shortest_uniform);
    WARN("point_mass_polygons, Delta t 1: uniform edges " << shortest_uniform << " to " << uniform_longest
                                                          << " m, plan time " << uniform.cost << "; adaptive (M = 4) "
                                                          << shortest_adaptive << " to " << adaptive_longest
                                                          << " m, plan time " << adaptive.cost);
    // Each adaptive edge's length is at most its length bound, which the step keeps within
    // the target (a step of delta always can: 2 sqrt 2 / 4 + sqrt 2 / 32 < target).
    // The uniform lattice's longest edges cruise at the speed bound (2, 2) for Delta t.
    REQUIRE(adaptive_longest <= target + 1e-9);
    REQUIRE(uniform_longest == Approx(2.0 * std::sqrt(2.0)).epsilon(1e-6));
  });
}

TEST_CASE("The two-link arm's inverse dynamics inverts its dynamics and its torque-rate bound holds", "[lattice]") {
  // inverse_dynamics against f (13.148): f(x, u(q, q', a)) has the acceleration a. The rate
  // bound of Figure 14.15b against central differences of u along random arcs.
  const Arm arm = std::get<Arm>(kp::io::builtin_scenario("two_link_arm").system);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI), speed(-4.0, 4.0), accel(-30.0, 30.0);
  double tightest = 0.0;  // the largest |du_i/dt| / bound seen (<= 1)
  for (int trial = 0; trial < 500; ++trial) {
    const Eigen::Vector4d x(angle(rng), angle(rng), speed(rng), speed(rng));
    const Eigen::Vector2d a(accel(rng), accel(rng));
    const Eigen::Vector2d u = arm.inverse_dynamics(x.head<2>(), x.tail<2>(), a);
    const Eigen::Vector4d xdot = arm.f(x, u);
    REQUIRE((xdot.tail<2>() - a).norm() < 1e-10 * (1.0 + a.norm()));
    REQUIRE((xdot.head<2>() - x.tail<2>()).norm() == 0.0);
    const double T = 0.3;
    const Eigen::Vector2d bound = arm.torque_rate_bound(x.tail<2>(), x.tail<2>() + a * T, a);
    for (int k = 0; k <= 50; ++k) {
      const double t = T * k / 50.0, e = 1e-6;
      const auto torque = [&](double s) {
        const Eigen::Vector2d q = x.head<2>() + x.tail<2>() * s + 0.5 * a * s * s, w = x.tail<2>() + a * s;
        return Eigen::Vector2d(arm.inverse_dynamics(q, w, a));
      };
      const Eigen::Vector2d rate = (torque(t + e) - torque(t - e)) / (2.0 * e);
      for (int i = 0; i < 2; ++i) {
        REQUIRE(std::abs(rate(i)) <= bound(i) * (1.0 + 1e-6) + 1e-6);
        tightest = std::max(tightest, std::abs(rate(i)) / bound(i));
      }
    }
  }
  INFO("largest |du/dt| / bound: " << tightest);
  REQUIRE(tightest > 0.3);  // a bound, not a vacuous one
}

TEST_CASE("The arm's acceleration lattice has the vertices of (14.23) whose edges keep the torques within limits",
          "[lattice]") {
  // Figure 14.15 on the two-link arm of two_link_arm (max torque 30, gravity), its world emptied:
  // breadth-first from x_I at rest, the root and then every stage-1 vertex expanded. Brute force:
  // every sequence of at most two grid accelerations s A / K (s in {-K..K}^2), kept when the
  // torques along the arc, sampled densely here, stay within the limits. The planner's torque
  // check is certified, so its vertices must be among those of the sampled check, and must
  // include every sequence whose torques keep a margin of 0.05 N m.
  kp::io::Scenario scenario = kp::io::builtin_scenario("two_link_arm");
  scenario.world = std::make_shared<kp::collision::World2D>();
  const double dt = 0.2;
  const int K = 4;  // the default: 81 grid accelerations
  PlannerOptions options = arm_lattice_options(dt, K, 2);
  on_arm(scenario, [&](const Arm& arm, const auto& checker) {
    const Eigen::Vector4d x0 = scenario.start;
    // The grid's extent A_i: U'(x_I)'s bounding box (corners of M^-1 (u - c)), capped at the
    // speed bound 4 over Delta t.
    const Eigen::Matrix2d inverse = arm.mass_matrix(x0.head<2>()).inverse();
    const Eigen::Vector2d bias = arm.inverse_dynamics(x0.head<2>(), x0.tail<2>(), Eigen::Vector2d::Zero());
    Eigen::Vector2d extent = Eigen::Vector2d::Zero();
    for (const double u1 : {-30.0, 30.0})
      for (const double u2 : {-30.0, 30.0}) extent = extent.cwiseMax((inverse * (Eigen::Vector2d(u1, u2) - bias)).cwiseAbs());
    const Eigen::Vector2d alpha = extent.cwiseMin(Eigen::Vector2d::Constant(4.0 / dt * (1.0 - 1e-6))) / K;
    // One arc: admissible (bounds of the scenario, torques sampled with `slack`) and its end.
    const auto in_bounds = [&](const Eigen::Vector4d& x) {
      return (x.array() >= scenario.bounds.lower.array()).all() && (x.array() <= scenario.bounds.upper.array()).all();
    };
    const auto arc_end = [&](const Eigen::Vector4d& x, const Eigen::Vector2d& a) {
      Eigen::Vector4d y;
      y << x.head<2>() + x.tail<2>() * dt + 0.5 * a * dt * dt, x.tail<2>() + a * dt;
      return y;
    };
    const auto key = [&](const Eigen::Vector4d& x) {
      std::array<long long, 4> k{};
      for (int i = 0; i < 4; ++i) k[static_cast<std::size_t>(i)] = std::llround(x(i) * 1e7);
      return k;
    };
    std::set<std::array<long long, 4>> upper, lower;  // sampled with no margin / with 0.05 N m
    std::vector<Eigen::Vector4d> stage1;
    int ends_only = 0;  // arcs whose end torques are within limits but not the whole arc's
    const auto expand = [&](const Eigen::Vector4d& x, bool keep) {
      for (int s1 = -K; s1 <= K; ++s1)
        for (int s2 = -K; s2 <= K; ++s2) {
          if (s1 == 0 && s2 == 0 && x.tail<2>().isZero()) continue;
          const Eigen::Vector2d a(s1 * alpha(0), s2 * alpha(1));
          const Eigen::Vector4d y = arc_end(x, a);
          // positions: extremes where a speed crosses 0; speeds are monotone
          bool bounded = in_bounds(y);
          for (int i = 0; i < 2; ++i)
            if (a(i) != 0.0) {
              const double t = -x(2 + i) / a(i);
              if (t > 0.0 && t < dt) bounded = bounded && std::abs(x(i) + x(2 + i) * t + 0.5 * a(i) * t * t) <= M_PI;
            }
          if (!bounded) continue;
          const bool ends = arm_arc_within(arm, x, a, 0.0, 0.0) && arm_arc_within(arm, y, a, 0.0, 0.0);
          if (!arm_arc_within(arm, x, a, dt, 0.0)) {
            ends_only += ends;
            continue;
          }
          upper.insert(key(y));
          if (arm_arc_within(arm, x, a, dt, 0.05)) lower.insert(key(y));
          if (keep) stage1.push_back(y);
        }
    };
    upper.insert(key(x0));
    lower.insert(key(x0));
    expand(x0, true);
    const std::size_t first_stage = stage1.size();
    for (std::size_t k = 0; k < first_stage; ++k) expand(stage1[k], false);
    REQUIRE(first_stage > 4);
    options.max_iterations = 1 + first_stage;
    kp::planners::detail::LatticeRun<Arm, std::decay_t<decltype(checker)>> run(arm, checker, x0, scenario.goal,
                                                                                scenario.bounds, options);
    const auto result = run.run();
    REQUIRE(result.message == "iteration limit");
    std::set<std::array<long long, 4>> found;
    for (const auto& [x, index] : run.lattice_states()) {
      // (14.23) with the units alpha_i dt^2 / 2 and alpha_i dt, and p = w mod 2.
      for (int i = 0; i < 2; ++i) {
        REQUIRE(x(i) == Approx(x0(i) + index(i) * 0.5 * alpha(i) * dt * dt).margin(1e-12));
        REQUIRE(x(2 + i) == Approx(index(2 + i) * alpha(i) * dt).margin(1e-12));
        REQUIRE((index(i) - index(2 + i)) % 2 == 0);
      }
      found.insert(key(x));
    }
    INFO("vertices: planner " << found.size() << ", sampled " << upper.size() << ", with margin " << lower.size()
                              << "; arcs refused inside but not at their ends: " << ends_only);
    REQUIRE(std::includes(upper.begin(), upper.end(), found.begin(), found.end()));
    REQUIRE(std::includes(found.begin(), found.end(), lower.begin(), lower.end()));
    REQUIRE(found.size() > 50);
    // Figure 14.15b matters here: some grid accelerations are admissible at both ends of their
    // arc and not in between, and the planner refuses those arcs.
    REQUIRE(ends_only > 0);
  });
}

TEST_CASE("The arm's acceleration lattice plans two_link_arm and the arm follows the lattice's accelerations",
          "[lattice]") {
  // The scenario as it is (three obstacles, gravity, |u_i| <= 30): the plan re-simulated here
  // checks out, and at every multiple of Delta t before the goal connection its speeds are
  // lattice speeds (integer multiples of alpha_i Delta t), so the torques do hold the lattice's
  // accelerations. Simulated with RK4 at h / 10, the same torques (held over steps of h) end in
  // X_G too and stay within 0.01 rad/s and 1e-3 rad of the plan: holding a torque over a step
  // is what separates the arm from the lattice's arc between steps, by O(h).
  const kp::io::Scenario scenario = kp::io::builtin_scenario("two_link_arm");
  const double dt = 0.2;
  on_arm(scenario, [&](const Arm& arm, const auto& checker) {
    const Eigen::Vector4d x0 = scenario.start;
    for (const int K : {2, 4}) {
      const PlannerOptions options = arm_lattice_options(dt, K);
      const auto result = kp::planners::lattice(arm, checker, x0, scenario.goal, scenario.bounds, options);
      INFO("K = " << K << ": " << result.message << ", plan " << result.controls.duration() << " s, "
                  << result.stats.nodes << " vertices");
      REQUIRE(result.exact);
      check_plan(scenario, arm, checker, x0, result, options.step, false);
      for (const auto& segment : result.controls.segments())
        REQUIRE(segment.action.cwiseAbs().maxCoeff() <= 30.0);
      kp::RK4 rk4;
      const auto fine = kp::simulate(arm, x0, result.controls, rk4, options.step / 10.0);
      REQUIRE(scenario.goal.contains(fine.final_state()));
      double position_gap = 0.0, speed_gap = 0.0;
      for (const double t : result.trajectory.times()) {
        Eigen::VectorXd d(4);
        arm.topology().difference(result.trajectory.at(t), fine.at(t), d);  // angles the short way round
        position_gap = std::max(position_gap, d.head(2).cwiseAbs().maxCoeff());
        speed_gap = std::max(speed_gap, d.tail(2).cwiseAbs().maxCoeff());
      }
      INFO("gaps to the simulation at h / 10: " << position_gap << " rad, " << speed_gap << " rad/s");
      REQUIRE(position_gap < 1e-3);
      REQUIRE(speed_gap < 1e-2);
      const int vertices = static_cast<int>(std::floor(result.controls.duration() / dt + 1e-9)) - 2;
      REQUIRE(vertices >= 3);
      // The speed unit alpha_i dt: U'(x_I)'s extents (162 and 478 rad/s^2) exceed 4 / dt, so
      // A_i = 4 (1 - 1e-6) / dt on both joints and alpha_i dt = 4 (1 - 1e-6) / K.
      const double unit = 4.0 * (1.0 - 1e-6) / K;
      double largest_gap = 0.0;
      for (int k = 1; k <= vertices; ++k) {
        const Eigen::Vector4d x = result.trajectory.at(k * dt);
        for (const double w : {x(2), x(3)}) largest_gap = std::max(largest_gap, std::abs(w / unit - std::round(w / unit)) * unit);
      }
      // To rounding, but for a step whose correcting torque is clipped at the limit (an arc whose
      // certified torque reaches 30 N m): 2.3e-9 rad/s at K = 2, 1.1e-8 at K = 4, well within the
      // room of 4e-6 rad/s the lattice leaves below the speed bound.
      INFO("largest gap to a lattice speed: " << largest_gap);
      REQUIRE(largest_gap < 1e-7);
    }
  });
}

TEST_CASE("Enlarging U_d (lattice_action_levels) never lengthens the double integrator's plan", "[lattice]") {
  // With K levels the lattice of K = 1 embeds in that of any multiple of it (every unit divides
  // by K, every action of {-1, 0, 1} a_i is one of {-K..K} a_i / K), so A*'s least time on it can
  // only fall.
  const kp::io::Scenario scenario = free_point_mass(Eigen::Vector4d(12.0, 7.0, 0.0, 0.0), 0.3, 0.3);
  on_point_mass(scenario, [&](const auto& sys, const auto& checker) {
    double previous = std::numeric_limits<double>::infinity();
    for (const int K : {1, 2, 4}) {
      PlannerOptions options = lattice_options(1.0);
      options.lattice_action_levels = K;
      const auto result = kp::planners::lattice(sys, checker, PointMass::State(scenario.start), scenario.goal,
                                                scenario.bounds, options);
      REQUIRE(result.exact);
      check_plan(scenario, sys, checker, PointMass::State(scenario.start), result, options.step, false);
      INFO("K = " << K << ": plan " << result.controls.duration() << " s");
      REQUIRE(result.controls.duration() <= previous + 1e-9);
      previous = result.controls.duration();
    }
  });
}

TEST_CASE("The lattice refuses what it cannot plan, with clear messages", "[lattice]") {
  const kp::io::Scenario point_mass = kp::io::builtin_scenario("point_mass_polygons");
  PlannerOptions options = lattice_options(0.5);
  REQUIRE_THROWS_WITH(kp::planners::plan_scenario(kp::io::builtin_scenario("bug_trap"), "lattice", options,
                                                  [](const auto&, const auto&, const auto&) { return 0; }),
                      Contains("lattice: the lattice applies to chains of integrators (Integrators) of order 1 to 3 and to "
                               "fully actuated mechanical systems with inverse dynamics (TwoLinkArm) only"));
  options.lattice_search = 3;
  REQUIRE_THROWS_WITH(kp::planners::plan_scenario(point_mass, "lattice", options,
                                                  [](const auto&, const auto&, const auto&) { return 0; }),
                      Contains("lattice: lattice_search must be 0 (A*), 1 (Dijkstra) or 2 (breadth-first), got 3"));
  options = lattice_options(0.5);
  options.lattice_subdivisions = 0;
  REQUIRE_THROWS_WITH(kp::planners::plan_scenario(point_mass, "lattice", options,
                                                  [](const auto&, const auto&, const auto&) { return 0; }),
                      Contains("lattice: lattice_subdivisions must lie in [1, 64], got 0"));
  kp::io::Scenario fourth_order = point_mass;
  fourth_order.system = kp::systems::IntegratorChain<>(4, 2, 1.0);
  fourth_order.start = Eigen::VectorXd::Zero(8);
  fourth_order.start.head(2) << 1.5, 1.5;
  fourth_order.goal = kp::Goal::ball(Eigen::VectorXd::Constant(8, 1.0), 0.5, kp::Topology(8));
  fourth_order.bounds.lower = Eigen::VectorXd::Constant(8, -2.0);
  fourth_order.bounds.upper = Eigen::VectorXd::Constant(8, 20.0);
  REQUIRE_THROWS_WITH(kp::planners::plan_scenario(fourth_order, "lattice", lattice_options(0.5),
                                                  [](const auto&, const auto&, const auto&) { return 0; }),
                      Contains("lattice: the integrator lattice needs a chain of integrators of order 1 to 3, got order 4"));
  options = lattice_options(0.5);
  options.lattice_action_levels = 65;
  REQUIRE_THROWS_WITH(kp::planners::plan_scenario(point_mass, "lattice", options,
                                                  [](const auto&, const auto&, const auto&) { return 0; }),
                      Contains("lattice: lattice_action_levels must lie in [0, 64] (0: automatic), got 65"));
  options.lattice_action_levels = -1;
  REQUIRE_THROWS_WITH(kp::planners::plan_scenario(point_mass, "lattice", options,
                                                  [](const auto&, const auto&, const auto&) { return 0; }),
                      Contains("lattice_action_levels must lie in [0, 64]"));
  // The acceleration lattice needs torque limits (U' would be all of R^n).
  kp::io::Scenario unbounded_arm = kp::io::builtin_scenario("two_link_arm");
  kp::systems::TwoLinkArmParameters arm_parameters;
  arm_parameters.max_torque = std::numeric_limits<double>::infinity();
  unbounded_arm.system = kp::systems::TwoLinkArm(arm_parameters);
  REQUIRE_THROWS_WITH(kp::planners::plan_scenario(unbounded_arm, "lattice", arm_lattice_options(0.2, 2),
                                                  [](const auto&, const auto&, const auto&) { return 0; }),
                      Contains("lattice: the acceleration lattice needs finite torque limits on each joint, joint 0 "
                               "allows [-inf, inf]"));
  // A planar arm has no torque-rate bound (yet): refused by name.
  kp::io::Scenario planar_arm = kp::io::builtin_scenario("two_link_arm");
  kp::systems::PlanarArmParameters planar;
  planar.link_lengths = {1.0, 1.0};
  planar.com_distances = {0.5, 0.5};
  planar.masses = {1.0, 1.0};
  planar.inertias = {0.1, 0.1};
  planar.max_torque = 30.0;
  planar_arm.system = kp::systems::PlanarArm(planar);
  REQUIRE_THROWS_WITH(kp::planners::plan_scenario(planar_arm, "lattice", arm_lattice_options(0.2, 2),
                                                  [](const auto&, const auto&, const auto&) { return 0; }),
                      Contains("fully actuated mechanical systems with inverse dynamics (TwoLinkArm) only"));
  options = lattice_options(0.5);
  options.max_refinements = -1;
  REQUIRE_THROWS_WITH(kp::planners::plan_scenario(point_mass, "lattice", options,
                                                  [](const auto&, const auto&, const auto&) { return 0; }),
                      Contains("lattice: max_refinements must lie in [0, 20], got -1"));
  options = lattice_options(0.5);
  options.primitive_duration = -1.0;
  REQUIRE_THROWS_WITH(kp::planners::plan_scenario(point_mass, "lattice", options,
                                                  [](const auto&, const auto&, const auto&) { return 0; }),
                      Contains("lattice: primitive_duration"));
  // By name, on the scenario's own problem.
  options = lattice_options(0.5);
  const bool solved = kp::planners::plan_scenario(point_mass, "lattice", options,
                                                  [](const auto&, const auto&, const auto& r) { return r.exact; });
  REQUIRE(solved);
}
