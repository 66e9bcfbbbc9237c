// The maneuver automaton of Section 14.2.3 (Figure 14.8; planners/maneuver_automaton.hpp) for
// the car with gears, checked against mathematics: its maneuvers end in their target modes, a
// straight run in free space against the minimum time of a speed- and acceleration-bounded
// motion, every plan a walk in the automaton (re-simulated independently), and reversing only
// through the stopped car.
#include <catch2/catch.hpp>

#include <cmath>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "kinoplan/collision/world.hpp"
#include "kinoplan/core/goal.hpp"
#include "kinoplan/io/scenario.hpp"
#include "kinoplan/planners/maneuver_automaton.hpp"
#include "kinoplan/planners/plan.hpp"
#include "planner_test_support.hpp"

using kinoplan::planners::PlannerOptions;
using namespace planner_test;
using Catch::Matchers::Contains;

namespace {

using Car = kp::systems::SecondOrderCar;
using Automaton = kp::planners::ManeuverAutomaton<Car>;

PlannerOptions automaton_options(double dt) {
  PlannerOptions options;
  options.time_limit = 60.0;
  options.max_iterations = 2000000;
  options.primitive_duration = dt;
  options.step = 0.05;
  options.max_refinements = 0;
  return options;
}

template <class F>
void on_car(const kp::io::Scenario& scenario, F&& f) {
  kp::io::visit_checker(scenario, [&](const auto& sys, const auto& checker) {
    using S = std::decay_t<decltype(sys)>;
    if constexpr (std::is_same_v<S, Car>) f(sys, checker);
    else unsupported(scenario.name);
  });
}

// second_order_car with its world emptied and the goal a box around `center` (speed within 0.25).
kp::io::Scenario free_car(const Eigen::Matrix<double, 5, 1>& start, const Eigen::Matrix<double, 5, 1>& center,
                          double position, double heading) {
  kp::io::Scenario scenario = kp::io::builtin_scenario("second_order_car");
  scenario.world = std::make_shared<kp::collision::World2D>();
  scenario.start = start;
  Eigen::VectorXd tolerance(5);
  tolerance << position, position, heading, 0.25, std::numeric_limits<double>::infinity();
  scenario.goal = kp::Goal::box(center, tolerance, scenario.goal.topology());
  return scenario;
}

// Every primitive of the plan is allowed in the mode it starts from, and the re-simulated state
// at the end of each (but a last one cut at X_G) has its target mode's trim values.
template <class Run, class Result>
void check_walk(const Automaton& automaton, const Run& run, const Result& result, const Eigen::VectorXd& x0,
                double dt, int& reverse_modes) {
  const auto primitives = run.plan_primitives();
  REQUIRE(!primitives.empty());
  int mode = automaton.mode_of(x0);
  REQUIRE(mode >= 0);
  double t = 0.0;
  for (std::size_t k = 0; k < primitives.size(); ++k) {
    const auto [from, primitive] = primitives[k];
    REQUIRE(from == mode);
    double duration = 0.0;
    if (primitive < 0) {
      REQUIRE(automaton.modes()[static_cast<std::size_t>(mode)].moves);
      duration = dt;
    } else {
      const auto& maneuver = automaton.maneuvers()[static_cast<std::size_t>(primitive)];
      REQUIRE(maneuver.from == mode);
      mode = maneuver.to;
      duration = maneuver.controls.duration();
    }
    if (automaton.modes()[static_cast<std::size_t>(mode)].trim(0) < 0.0) ++reverse_modes;
    t += duration;
    if (k + 1 < primitives.size()) {
      const Eigen::VectorXd x = result.trajectory.at(t);
      INFO("primitive " << k << " ends at s = " << x(3) << ", phi = " << x(4));
      REQUIRE(automaton.mode_distance(x, mode) < 1e-9);
    }
  }
}

}  // namespace

TEST_CASE("The car-with-gears automaton has maneuvers that end in their modes and refuses malformed ones",
          "[maneuver]") {
  const kp::io::Scenario scenario = kp::io::builtin_scenario("second_order_car");
  const Car car = std::get<Car>(scenario.system);
  const Automaton automaton = kp::planners::default_car_with_gears(car, 0.05);
  // 4 gears x 3 steering angles; maneuvers: 3 adjacent gear pairs both ways per steering angle,
  // 2 adjacent steering pairs both ways per gear.
  REQUIRE(automaton.mode_count() == 12);
  REQUIRE(automaton.maneuvers().size() == 3 * 2 * 3 + 2 * 2 * 4);
  for (const auto& maneuver : automaton.maneuvers()) {
    const auto& a = automaton.modes()[static_cast<std::size_t>(maneuver.from)];
    const auto& b = automaton.modes()[static_cast<std::size_t>(maneuver.to)];
    // No maneuver reverses the car's direction: that takes the stopped gear in between.
    REQUIRE(a.trim(0) * b.trim(0) >= 0.0);
    // Each maneuver changes one trim coordinate, at the full rate: |delta| / rate.
    const double ds = std::abs(b.trim(0) - a.trim(0)), dphi = std::abs(b.trim(1) - a.trim(1));
    REQUIRE(((ds == 0.0) != (dphi == 0.0)));
    REQUIRE(maneuver.controls.duration() ==
            Approx(ds > 0.0 ? ds / car.parameters().max_acceleration : dphi / car.parameters().max_steer_rate));
  }
  REQUIRE(automaton.speed_bound() == Approx(1.0).epsilon(1e-8));
  // The stopped car's trims do not move; every other one does.
  for (const auto& mode : automaton.modes()) REQUIRE(mode.moves == (mode.trim(0) != 0.0));
  REQUIRE_THROWS_WITH(kp::planners::car_with_gears(car, {0.5, 1.0}, {0.0}, 0.05),
                      Contains("car_with_gears: gear_speeds must include 0"));
  REQUIRE_THROWS_WITH(kp::planners::car_with_gears(car, {0.0, 1.5}, {0.0}, 0.05),
                      Contains("car_with_gears: gear_speeds must lie within +-1, got 1.5"));
  REQUIRE_THROWS_WITH(kp::planners::car_with_gears(car, {0.0, 1.0}, {0.3, -0.3}, 0.05),
                      Contains("car_with_gears: steering_angles must be increasing"));
  // A maneuver that claims the wrong target: simulated, it ends 0.5 m/s short.
  std::vector<Automaton::Mode> modes = {{"stop", Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d::Zero(), false},
                                        {"fast", Eigen::Vector2d(1.0, 0.0), Eigen::Vector2d::Zero(), true}};
  Automaton::Maneuver short_push;
  short_push.name = "push";
  short_push.from = 0;
  short_push.to = 1;
  short_push.controls.append(Eigen::Vector2d(0.5, 0.0), 1.0);
  REQUIRE_THROWS_WITH(Automaton(car, {3, 4}, modes, {short_push}, 0.05),
                      Contains("ManeuverAutomaton: maneuver push does not end in mode fast"));
  short_push.to = 2;
  REQUIRE_THROWS_WITH(Automaton(car, {3, 4}, modes, {short_push}, 0.05), Contains("not modes of the automaton"));
  modes[1].hold = Eigen::Vector2d(0.5, 0.0);
  REQUIRE_THROWS_WITH(Automaton(car, {3, 4}, modes, {}, 0.05),
                      Contains("mode fast: its hold action does not keep its trim values"));
}

TEST_CASE("In free space the automaton's straight run is within Delta t of the minimum time", "[maneuver]") {
  // From rest at (3, 3) heading pi/4 to a box 12 m ahead on the same line (half-widths 0.3 m,
  // speed within 0.25). Any motion with |s| <= 1 and |s'| <= 0.5 that enters the box at speed
  // <= 0.25 covers at least D = 12 - 0.3 sqrt(2) m: accelerating for 2 s (1 m), cruising, and
  // braking from 1 to 0.25 in 1.5 s (0.9375 m), it takes at least 3.5 + (D - 1.9375) s. The
  // automaton accelerates and brakes at the same rate through its gears, so only its cruise is
  // quantised by Delta t.
  const double c = std::cos(std::numbers::pi / 4);
  Eigen::Matrix<double, 5, 1> start, center;
  start << 3.0, 3.0, std::numbers::pi / 4, 0.0, 0.0;
  center << 3.0 + 12.0 * c, 3.0 + 12.0 * c, std::numbers::pi / 4, 0.0, 0.0;
  const kp::io::Scenario scenario = free_car(start, center, 0.3, std::numeric_limits<double>::infinity());
  const double distance = 12.0 - 0.3 * std::sqrt(2.0);
  const double minimum = 3.5 + (distance - 1.9375);
  on_car(scenario, [&](const Car& car, const auto& checker) {
    const Automaton automaton = kp::planners::default_car_with_gears(car, 0.05);
    for (const double dt : {1.0, 0.5}) {
      const PlannerOptions options = automaton_options(dt);
      kp::planners::detail::ManeuverSearchRun<Car, std::decay_t<decltype(checker)>> run(
          car, checker, automaton, start, scenario.goal, scenario.bounds, options);
      const auto result = run.run();
      INFO("Delta t = " << dt << ": " << result.message << ", plan " << result.controls.duration() << " s against "
                        << minimum << " s, " << result.stats.nodes << " vertices");
      REQUIRE(result.exact);
      check_plan(scenario, car, checker, start, result, options.step, false);
      REQUIRE(result.controls.duration() >= minimum - 1e-9);
      REQUIRE(result.controls.duration() <= minimum + dt + 1e-9);
    }
  });
}

TEST_CASE("The automaton plans second_order_car as a walk in the automaton and reverses through the stopped car",
          "[maneuver]") {
  SECTION("second_order_car among its obstacles") {
    const kp::io::Scenario scenario = kp::io::builtin_scenario("second_order_car");
    on_car(scenario, [&](const Car& car, const auto& checker) {
      const Automaton automaton = kp::planners::default_car_with_gears(car, 0.05);
      const PlannerOptions options = automaton_options(0.5);
      kp::planners::detail::ManeuverSearchRun<Car, std::decay_t<decltype(checker)>> run(
          car, checker, automaton, scenario.start, scenario.goal, scenario.bounds, options);
      const auto result = run.run();
      INFO(result.message << ", plan " << result.controls.duration() << " s, " << result.stats.nodes << " vertices");
      REQUIRE(result.exact);
      check_plan(scenario, car, checker, Car::State(scenario.start), result, options.step, false);
      int reverse = 0;
      check_walk(automaton, run, result, scenario.start, options.primitive_duration, reverse);
      // The same plan by name, through plan_scenario.
      const double by_name = kp::planners::plan_scenario(scenario, "maneuver-automaton", options,
                                                         [](const auto&, const auto&, const auto& r) { return r.cost; });
      REQUIRE(by_name == result.cost);
    });
  }
  SECTION("a goal 3 m behind the car") {
    Eigen::Matrix<double, 5, 1> start, center;
    start << 10.0, 10.0, 0.0, 0.0, 0.0;
    center << 7.0, 10.0, 0.0, 0.0, 0.0;
    const kp::io::Scenario scenario = free_car(start, center, 0.3, 0.2);
    on_car(scenario, [&](const Car& car, const auto& checker) {
      const Automaton automaton = kp::planners::default_car_with_gears(car, 0.05);
      const PlannerOptions options = automaton_options(0.5);
      kp::planners::detail::ManeuverSearchRun<Car, std::decay_t<decltype(checker)>> run(
          car, checker, automaton, start, scenario.goal, scenario.bounds, options);
      const auto result = run.run();
      INFO(result.message << ", plan " << result.controls.duration() << " s, " << result.stats.nodes << " vertices");
      REQUIRE(result.exact);
      check_plan(scenario, car, checker, start, result, options.step, false);
      int reverse = 0;
      check_walk(automaton, run, result, start, options.primitive_duration, reverse);
      REQUIRE(reverse > 0);  // backwards, in the reverse gear
      // Straight back: accelerate to -0.5 (1 s, 0.25 m), cruise, brake (<= 1 s): no faster than
      // the reverse gear allows over 3 - 0.3 m.
      REQUIRE(result.controls.duration() >= 1.0 + (2.7 - 0.25 - 0.1875) / 0.5 + 0.5 - 1e-9);
    });
  }
}

TEST_CASE("The maneuver automaton refuses what it cannot plan, with clear messages", "[maneuver]") {
  PlannerOptions options = automaton_options(0.5);
  REQUIRE_THROWS_WITH(kp::planners::plan_scenario(kp::io::builtin_scenario("bug_trap"), "maneuver-automaton", options,
                                                  [](const auto&, const auto&, const auto&) { return 0; }),
                      Contains("maneuver-automaton: applies to the second-order car (SecondOrderCar) only"));
  kp::io::Scenario moving = kp::io::builtin_scenario("second_order_car");
  moving.start(3) = 0.3;
  REQUIRE_THROWS_WITH(kp::planners::plan_scenario(moving, "maneuver-automaton", options,
                                                  [](const auto&, const auto&, const auto&) { return 0; }),
                      Contains("maneuver-automaton: x_I is in no mode of the automaton (s = 0.3, phi = 0)"));
  options.step = -1.0;
  REQUIRE_THROWS_WITH(kp::planners::plan_scenario(kp::io::builtin_scenario("second_order_car"), "maneuver-automaton",
                                                  options, [](const auto&, const auto&, const auto&) { return 0; }),
                      Contains("maneuver-automaton: step"));
}
