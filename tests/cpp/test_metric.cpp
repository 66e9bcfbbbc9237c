// NEAREST of the RDT family. The curve metrics (include/kinoplan/planners/metric.hpp): the lower
// bounds behind their dominance of the topology metric hold on random pose pairs (so the
// kd-tree's pruning is sound), nearest points under them equal a brute-force scan with the exact
// costs, and the RDT measuring with them plans valid, re-simulated paths. The swath resolution
// (tree.hpp, swath_stride): NEAREST equals a brute-force scan over exactly the indexed points.
#include <catch2/catch.hpp>

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "kinoplan/core/topology.hpp"
#include "kinoplan/curves/dubins.hpp"
#include "kinoplan/curves/reeds_shepp.hpp"
#include "kinoplan/nn/kdtree.hpp"
#include "kinoplan/planners/metric.hpp"
#include "kinoplan/planners/rdt.hpp"
#include "kinoplan/planners/tree.hpp"
#include "planner_test_support.hpp"

namespace kp = kinoplan;
using kp::planners::RdtMetric;
using kp::systems::CarSpeeds;
using namespace planner_test;

namespace {

Eigen::Vector3d random_pose(std::mt19937_64& rng, double extent) {
  std::uniform_real_distribution<double> p(-extent, extent), a(-kp::pi, kp::pi);
  return {p(rng), p(rng), a(rng)};
}

kp::systems::SimpleCar car(CarSpeeds speeds) {
  kp::systems::SimpleCarParameters p;
  p.wheelbase = 0.8;
  p.max_steer = 0.5;
  p.speeds = speeds;
  p.max_speed = 2.0;
  return kp::systems::SimpleCar(p);
}

kp::systems::DifferentialDrive drive() {
  kp::systems::DifferentialDriveParameters p;
  p.wheel_radius = 0.3;
  p.axle_length = 0.7;
  p.max_wheel_speed = 4.0;
  return kp::systems::DifferentialDrive(p);
}

// A topology with unequal weights, so that the dominance constant is not trivially 1.
kp::Topology weighted(kp::Topology t) {
  t.set_weight(0, 1.5);
  t.set_weight(1, 0.5);
  t.set_weight(2, 2.0);
  return t;
}

// cost >= a |dp|, cost >= b |dtheta| and cost >= dominance * rho on random pairs; and the bounds
// are the true rates: equalities on a straight drive and on a pure turn (`turn`: the pose after
// turning left by phi from the origin, on the tightest circle).
template <class Steering, class Turn>
void check_bounds(const Steering& steering, const kp::Topology& topology, Turn&& turn) {
  std::mt19937_64 rng(7);
  const RdtMetric<Eigen::Vector3d> metric(topology, steering, false);
  const auto [a, b] = steering.lower_bound_rates();
  for (int i = 0; i < 20000; ++i) {
    const Eigen::Vector3d x0 = random_pose(rng, 10.0);
    Eigen::Vector3d x1 = random_pose(rng, 10.0);
    if (i % 4 == 0) x1.head<2>() = x0.head<2>() + 1e-3 * x1.head<2>();  // turning in place (or nearly)
    const double cost = steering.cost(x0, x1);
    REQUIRE(metric(x0, x1) == cost);
    const double dp = (x1.head<2>() - x0.head<2>()).norm();
    const double dtheta = std::abs(kp::wrap_angle(x1(2) - x0(2)));
    REQUIRE(cost >= a * dp * (1.0 - 1e-12));
    REQUIRE(cost >= b * dtheta * (1.0 - 1e-9) - 1e-12);
    REQUIRE(cost >= metric.dominance() * topology.distance(x0, x1) * (1.0 - 1e-12));
    // The early-out: the exact cost, or +inf only when the cost exceeds `best`.
    const double best = 0.5 * cost + 0.2 * (i % 10);
    const double bounded = metric.bounded(x0, x1, best);
    REQUIRE((bounded == cost || (std::isinf(bounded) && cost > best)));
  }
  const Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  REQUIRE(steering.cost(origin, Eigen::Vector3d(3.0, 0.0, 0.0)) == Approx(3.0 * a).epsilon(1e-12));
  for (const double phi : {0.3, 1.0, 2.5})
    REQUIRE(steering.cost(origin, turn(phi)) == Approx(b * phi).epsilon(1e-9));
}

// The pose after a left arc of angle phi on the circle of radius rho from the origin.
auto arc(double rho) {
  return [rho](double phi) { return Eigen::Vector3d(rho * std::sin(phi), rho * (1.0 - std::cos(phi)), phi); };
}

}  // namespace

TEST_CASE("curve metrics bound the planar distance and the heading change", "[metric]") {
  SECTION("Dubins") {
    const auto c = car(CarSpeeds::dubins);
    check_bounds(kp::planners::CarSteering(c, "test"), weighted(c.topology()), arc(c.minimum_turning_radius()));
  }
  SECTION("Reeds-Shepp") {
    const auto c = car(CarSpeeds::reeds_shepp);
    check_bounds(kp::planners::CarSteering(c, "test"), weighted(c.topology()), arc(c.minimum_turning_radius()));
  }
  SECTION("Balkcom-Mason") {
    const auto d = drive();
    check_bounds(kp::planners::DriveSteering(d, "test"), weighted(d.topology()),
                 [](double phi) { return Eigen::Vector3d(0.0, 0.0, phi); });  // in place
  }
}

TEST_CASE("nearest under a curve metric equals a brute-force scan of the exact costs", "[metric]") {
  for (const bool reversed : {false, true}) {
    for (const CarSpeeds speeds : {CarSpeeds::dubins, CarSpeeds::reeds_shepp}) {
      const auto c = car(speeds);
      const kp::Topology topology = weighted(c.topology());
      const RdtMetric<Eigen::Vector3d> metric(topology, kp::planners::CarSteering(c, "test"), reversed);
      const double radius = c.minimum_turning_radius();
      std::mt19937_64 rng(11);
      kp::nn::KdTree<3> tree(topology);
      std::vector<Eigen::Vector3d> points;
      std::vector<bool> active;
      long evaluations = 0, queries = 0;
      for (int i = 0; i < 3000; ++i) {
        points.push_back(random_pose(rng, 20.0));
        tree.add(points.back());
        active.push_back(true);
        if (i % 7 == 3) {  // some points leave the search
          tree.deactivate(i);
          active[static_cast<std::size_t>(i)] = false;
        }
        if (i % 10 != 0) continue;
        const Eigen::Vector3d q = random_pose(rng, 20.0);
        // The exact cost from the point to q (from q to the point when reversed), computed here
        // from the curves themselves.
        const auto exact = [&](const Eigen::Vector3d& p) {
          const Eigen::Vector3d& from = reversed ? q : p;
          const Eigen::Vector3d& to = reversed ? p : q;
          return (speeds == CarSpeeds::dubins ? kp::curves::dubins_distance(from, to, radius)
                                              : kp::curves::reeds_shepp_distance(from, to, radius)) /
                 c.parameters().max_speed;
        };
        kp::nn::Neighbor brute;
        for (std::size_t j = 0; j < points.size(); ++j)
          if (active[j]) {
            const kp::nn::Neighbor candidate{static_cast<int>(j), exact(points[j])};
            if (kp::nn::closer(candidate, brute)) brute = candidate;
          }
        const kp::nn::Neighbor found = tree.nearest_dominating(q, metric.dominance(), [&](int id, double best) {
          ++evaluations;
          return metric.bounded(points[static_cast<std::size_t>(id)], q, best);
        });
        ++queries;
        INFO("query " << i << (reversed ? " reversed" : ""));
        REQUIRE(found.id == brute.id);
        REQUIRE(found.distance == Approx(brute.distance).epsilon(1e-12));
      }
      // The pruning works: far fewer exact costs than points (about 2600 active at the end).
      REQUIRE(static_cast<double>(evaluations) / static_cast<double>(queries) < 300.0);
    }
  }
  const kp::nn::KdTree<3> empty{kp::Topology(3)};
  REQUIRE(empty.nearest_dominating(Eigen::Vector3d::Zero(), 1.0, [](int, double) { return 0.0; }).id == -1);
  REQUIRE_THROWS_WITH(empty.nearest_dominating(Eigen::Vector3d::Zero(), 0.0, [](int, double) { return 0.0; }),
                      Catch::Contains("scale must be positive"));
}

TEST_CASE("the metric of a system: curves where they exist, else the topology metric", "[metric]") {
  kp::planners::PlannerOptions options;
  REQUIRE_FALSE(options.curve_metric);  // opt-in (docs/planners.md has the measurements)
  REQUIRE_FALSE(kp::planners::rdt_metric(car(CarSpeeds::dubins), options, false).curve());
  options.curve_metric = true;
  REQUIRE(kp::planners::rdt_metric(car(CarSpeeds::dubins), options, false).curve());
  REQUIRE(kp::planners::rdt_metric(car(CarSpeeds::continuous), options, false).curve());
  REQUIRE(kp::planners::rdt_metric(drive(), options, true).curve());
  REQUIRE_FALSE(kp::planners::rdt_metric(car(CarSpeeds::tricycle), options, false).curve());
  kp::systems::DifferentialDriveParameters translate_rotate;
  translate_rotate.form = kp::systems::DriveForm::translate_rotate;
  REQUIRE_FALSE(kp::planners::rdt_metric(kp::systems::DifferentialDrive(translate_rotate), options, false).curve());
  REQUIRE_FALSE(kp::planners::rdt_metric(kp::systems::IntegratorChain<2, 2>(), options, false).curve());
  options.curve_metric = false;
  REQUIRE_FALSE(kp::planners::rdt_metric(car(CarSpeeds::dubins), options, false).curve());
  // A negative candidate count is refused by every planner.
  const kp::io::Scenario scenario = scenario_named("bug_trap");
  with_checker(scenario, [&](const auto& sys, const auto& checker) {
    kp::planners::PlannerOptions bad;
    bad.curve_candidates = -1;
    using S = std::decay_t<decltype(sys)>;
    const typename S::State x0 = scenario.start;
    REQUIRE_THROWS_WITH(kp::planners::rdt(sys, checker, x0, scenario.goal, scenario.bounds, bad),
                        Catch::Contains("curve_candidates must be non-negative"));
  });
  // The topology metric is Topology::distance itself.
  const auto c = car(CarSpeeds::dubins);
  const auto topology_metric = kp::planners::rdt_metric(c, options, false);
  const Eigen::Vector3d a(0.0, 0.0, 3.0), b(1.0, 2.0, -3.0);
  REQUIRE(topology_metric(a, b) == c.topology().distance(a, b));
}

TEST_CASE("the RDT plans with and without curve metrics", "[metric][rdt]") {
  for (const std::string name : {"bug_trap", "narrow_corridor", "narrow_corridor/reeds_shepp"}) {
    for (const int curve : {0, 1, 2}) {  // topology, exact curve nearest, the best of 8
      kp::planners::PlannerOptions options = rdt_test_options(2);
      options.curve_metric = curve > 0;
      options.curve_candidates = curve == 2 ? 8 : 0;
      const kp::io::Scenario scenario = scenario_named(name);
      with_checker(scenario, [&](const auto& sys, const auto& checker) {
        using S = std::decay_t<decltype(sys)>;
        const typename S::State x0 = scenario.start;
        const auto result = kp::planners::rdt(sys, checker, x0, scenario.goal, scenario.bounds, options);
        INFO(name << " metric " << curve << ": " << result.message);
        REQUIRE(result.exact);
        check_plan(scenario, sys, checker, x0, result, options.step);
        const auto birrt = kp::planners::rdt_bidirectional(sys, checker, x0, scenario.goal, scenario.bounds, options);
        REQUIRE(birrt.exact);
        check_plan(scenario, sys, checker, x0, birrt, options.step, false);  // a steering bridge lasts any time
      });
    }
  }
}

TEST_CASE("the indexed swath: the root and every stride-th state along each edge, and nothing else", "[metric][rdt]") {
  using Tree = kp::planners::SearchTree<Eigen::Vector2d, Eigen::Matrix<double, 1, 1>>;
  const kp::Topology topology(2);
  for (const int stride : {1, 3, 10}) {
    Tree tree(topology, Eigen::Vector2d::Zero(), Eigen::Matrix<double, 1, 1>::Zero(), 0.1, stride);
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::vector<bool> expected_indexed{true};  // the root
    for (int e = 0; e < 200; ++e) {
      const int parent = static_cast<int>(rng() % static_cast<std::uint64_t>(tree.vertex_count()));
      const int steps = 4 + static_cast<int>(rng() % 8);
      std::vector<Eigen::Vector2d> path{tree.state(parent)};
      const Eigen::Vector2d velocity(u(rng), u(rng));
      for (int k = 1; k <= steps; ++k) path.push_back(path.back() + 0.1 * velocity);
      tree.add_edge(parent, Eigen::Matrix<double, 1, 1>::Zero(), -1, path, steps);
      for (int k = 1; k <= steps; ++k) expected_indexed.push_back(k % stride == 0);
    }
    REQUIRE(tree.point_count() == static_cast<int>(expected_indexed.size()));
    for (int id = 0; id < tree.point_count(); ++id) REQUIRE(tree.is_indexed(id) == expected_indexed[static_cast<std::size_t>(id)]);
    for (int id = 0; id < tree.point_count(); id += 7) tree.deactivate(id);
    for (int q = 0; q < 300; ++q) {
      const Eigen::Vector2d x(2.0 * u(rng), 2.0 * u(rng));
      kp::nn::Neighbor brute;
      for (int id = 0; id < tree.point_count(); ++id)
        if (expected_indexed[static_cast<std::size_t>(id)] && id % 7 != 0) {
          const kp::nn::Neighbor c{id, (tree.point(id) - x).norm()};
          if (kp::nn::closer(c, brute)) brute = c;
        }
      const kp::nn::Neighbor found = tree.nearest(x);
      REQUIRE(found.id == brute.id);
      REQUIRE(found.distance == Approx(brute.distance).epsilon(1e-14));
    }
  }
  REQUIRE_THROWS_WITH(Tree(topology, Eigen::Vector2d::Zero(), Eigen::Matrix<double, 1, 1>::Zero(), 0.1, 0),
                      Catch::Contains("swath_stride must be positive"));
  // The automatic resolution: every step when refining (rrt-rc), half the primitive with U_d (the
  // Dubins car), the primitive's length without (the point mass's continuous U), or as given.
  kp::planners::PlannerOptions options;
  REQUIRE(kp::planners::detail::swath_stride(car(CarSpeeds::dubins), options, 10, false) == 5);
  REQUIRE(kp::planners::detail::swath_stride(car(CarSpeeds::dubins), options, 7, false) == 3);
  REQUIRE(kp::planners::detail::swath_stride(car(CarSpeeds::dubins), options, 1, false) == 1);
  REQUIRE(kp::planners::detail::swath_stride(car(CarSpeeds::dubins), options, 10, true) == 1);
  REQUIRE(kp::planners::detail::swath_stride(kp::systems::IntegratorChain<2, 2>(), options, 10, false) == 10);
  REQUIRE(kp::planners::detail::swath_stride(kp::systems::IntegratorChain<2, 2>(), options, 10, true) == 1);
  options.swath_stride = 4;
  REQUIRE(kp::planners::detail::swath_stride(kp::systems::IntegratorChain<2, 2>(), options, 10, false) == 4);
}
