// The planner "lattice-primitives" (planners/lattice_primitives.hpp): a scenario's simple car
// planned on the motion-primitive lattice of its rasterised world. Every plan is re-simulated and
// re-checked here against the polygonal world (FCL), independently of the occupancy grid the
// lattice searched, and compared with the optimal curves (Reeds-Shepp and Dubins distances are
// lower bounds on the length of any path of the car).

#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>
#include <string>

#include "kinoplan/collision/occupancy.hpp"
#include "kinoplan/curves/dubins.hpp"
#include "kinoplan/curves/reeds_shepp.hpp"
#include "kinoplan/io/scenario.hpp"
#include "kinoplan/planners/lattice_primitives.hpp"
#include "kinoplan/planners/plan.hpp"
#include "planner_test_support.hpp"

namespace {


using Catch::Matchers::Contains;
using kp::planners::PlannerOptions;
using Car = kp::systems::SimpleCar;
using CarChecker = kp::collision::PlanarValidityChecker<Car>;

PlannerOptions lattice_options() {
  PlannerOptions o;
  o.time_limit = 60.0;
  return o;
}

// Plans the scenario with lattice-primitives and checks the plan (planner_test::check_plan: the
// re-simulated trajectory valid in the polygonal world, in X_G, the result's final state, cost =
// duration) and its length against the optimal curve to the final state.
template <class F>
void plan_car(const kp::io::Scenario& scenario, const PlannerOptions& options, F&& check) {
  kp::io::visit_checker(scenario, [&](const auto& sys, const auto& checker) {
    using S = std::decay_t<decltype(sys)>;
    if constexpr (std::is_same_v<S, Car>) {
      const Eigen::Vector3d x0 = scenario.start;
      const auto result = kp::planners::lattice_primitives(sys, checker, x0, scenario.goal, scenario.bounds, options);
      CAPTURE(result.message, result.stats.iterations);
      planner_test::check_plan(scenario, sys, checker, x0, result, options.step, false);
      REQUIRE(result.exact);
      // The car covers v = 1 m/s: duration = path length >= the optimal curve's length.
      const double rho = sys.minimum_turning_radius();
      const Eigen::Vector3d end = result.trajectory.final_state();
      const bool forward_only = sys.parameters().speeds == kp::systems::CarSpeeds::dubins;
      const double optimum =
          forward_only ? kp::curves::dubins_distance(x0, end, rho) : kp::curves::reeds_shepp_distance(x0, end, rho);
      REQUIRE(result.cost >= optimum * (1.0 - 1e-6));
      for (const auto& segment : result.controls.segments()) {
        if (forward_only) REQUIRE(segment.action(0) > 0.0);
        REQUIRE(std::abs(segment.action(0)) == sys.parameters().max_speed);  // full speed, gear +-1
      }
      check(sys, result, optimum);
    } else {
      FAIL("not a simple car");
    }
  });
}

// A run expected to fail: its message.
std::string failure(const kp::io::Scenario& scenario, const PlannerOptions& options) {
  std::string message;
  kp::io::visit_checker(scenario, [&](const auto& sys, const auto& checker) {
    if constexpr (std::is_same_v<std::decay_t<decltype(sys)>, Car>) {
      const auto r = kp::planners::lattice_primitives(sys, checker, Eigen::Vector3d(scenario.start), scenario.goal,
                                                      scenario.bounds, options);
      REQUIRE_FALSE(r.solved);
      message = r.message;
    }
  });
  return message;
}

}  // namespace

TEST_CASE("lattice-primitives: plans the bug trap, the corridors and the empty world, valid in the polygonal world",
          "[lattice-primitives]") {
  // (Not parallel_parking: its slot is 1.2 m longer than the car, so the first lattice, r = 0.15 m,
  // is exhausted and r is halved; the 4.5 s this takes at -O3 is too long for the sanitizer build.)
  const std::string spec = GENERATE(std::string("bug_trap"), std::string("bug_trap/reeds_shepp"),
                                    std::string("narrow_corridor/reeds_shepp"), std::string("empty"));
  CAPTURE(spec);
  plan_car(planner_test::scenario_named(spec), lattice_options(),
           [](const Car&, const auto& result, double) { REQUIRE(result.message.find("goal reached") == 0); });
}

TEST_CASE("lattice-primitives: A* proper in free space stays within 10% of the Reeds-Shepp optimum",
          "[lattice-primitives]") {
  // ARA* down to weight 1 without analytic expansion: the lattice's optimum, which no path of the
  // car beats (>= Reeds-Shepp), and which a 72-heading lattice keeps close to it. The start turned
  // by 0.7 rad puts the lattice in a rotated frame.
  kp::io::Scenario scenario = planner_test::scenario_named("empty");
  const double start_heading = GENERATE(0.0, 0.7);
  scenario.start(2) = start_heading;
  PlannerOptions options = lattice_options();
  options.lattice_anytime = true;
  options.lattice_weight = 1.0;
  options.lattice_reverse_cost = 1.0;  // lattice cost = length = duration
  plan_car(scenario, options, [&](const Car&, const auto& result, double optimum) {
    CAPTURE(start_heading, result.cost, optimum);
    REQUIRE(result.cost <= 1.10 * optimum);
  });
}

TEST_CASE("lattice-primitives: the resolution is refined until the goal's lattice state lies in X_G",
          "[lattice-primitives]") {
  // theta_G = 0.45 steps of 2 pi / 72 from the start's heading with a tolerance of 0.02: 72
  // headings miss it by 0.039, 144 by 0.0044.
  kp::io::Scenario scenario = planner_test::scenario_named("empty");
  Eigen::VectorXd center = scenario.goal.center(), tolerance = *scenario.goal.tolerance();
  center(2) = 0.45 * 2.0 * std::numbers::pi / 72.0;
  tolerance(2) = 0.02;
  scenario.goal = kp::Goal::box(center, tolerance, scenario.goal.topology());
  PlannerOptions options = lattice_options();
  plan_car(scenario, options, [](const Car&, const auto& result, double) {
    REQUIRE_THAT(result.message, Contains("144 headings"));
  });
  options.max_refinements = 0;
  REQUIRE_THAT(failure(scenario, options), Contains("outside X_G at every resolution tried"));
}

TEST_CASE("lattice-primitives: a gap closed by the coarse rasterisation opens when the cells are halved",
          "[lattice-primitives]") {
  // A wall across the empty world at x = 10 with a gap y in [9.4, 10.6] for the default 1.5 x 0.8
  // robot. Grid lines fall at y = 0.3 + 0.6 k for r = 0.6 (the start, y = 3, is a cell centre):
  // the free cells of the gap span [9.9, 10.5], narrower than the robot. At r = 0.3 they span
  // [9.45, 10.35], and the robot centred on the cell centre y = 9.9 fits.
  kp::io::Scenario scenario = planner_test::scenario_named("empty");
  auto world = std::make_shared<kp::collision::World2D>();
  world->add_box({10.0, 4.7}, {0.5, 9.4});
  world->add_box({10.0, 15.3}, {0.5, 9.4});
  scenario.world = world;
  PlannerOptions options = lattice_options();
  options.lattice_resolution = 0.6;
  options.max_refinements = 0;
  REQUIRE(failure(scenario, options) == "lattice exhausted: no path");
  options.max_refinements = 2;
  plan_car(scenario, options, [](const Car&, const auto& result, double) {
    REQUIRE_THAT(result.message, Contains("r = 0.3 m"));
    // Through the gap: the plan crosses x = 10 within it.
    for (const auto& x : result.trajectory.states())
      if (std::abs(x(0) - 10.0) < 0.05) REQUIRE(std::abs(x(1) - 10.0) < 0.6);
  });
}

TEST_CASE("lattice-primitives: bad input", "[lattice-primitives]") {
  const auto run = [](const std::string& spec, const PlannerOptions& options) {
    return kp::planners::plan_scenario(planner_test::scenario_named(spec), "lattice-primitives", options,
                                       [](const auto&, const auto&, const auto& r) { return r.solved; });
  };
  PlannerOptions options = lattice_options();
  REQUIRE_THROWS_WITH(run("point_mass_polygons", options),
                      Contains("lattice-primitives: applies to the simple car"));
  REQUIRE_THROWS_WITH(run("bug_trap/tricycle", options), Contains("tricycle"));
  options.lattice_headings = 30;
  REQUIRE_THROWS_WITH(run("bug_trap", options),
                      Contains("lattice-primitives: lattice_headings must be a multiple of 4"));
  options = lattice_options();
  options.lattice_resolution = -0.1;
  REQUIRE_THROWS_WITH(run("bug_trap", options), Contains("lattice_resolution must be finite and non-negative"));
  options = lattice_options();
  options.lattice_weight = 0.5;
  REQUIRE_THROWS_WITH(run("bug_trap", options), Contains("lattice_weight must be >= 1"));
  options = lattice_options();
  options.lattice_reverse_cost = std::nan("");
  REQUIRE_THROWS_WITH(run("bug_trap", options), Contains("lattice_reverse_cost must be >= 1"));
}
