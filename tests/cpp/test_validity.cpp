// PlanarValidityChecker: state validity (bounds, phase constraints, collision), clearance, and
// segment validity by bisection with a clearance certificate, checked against closed forms and
// brute-force dense sampling of the pose segment.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>
#include <vector>

#include "kinoplan/collision/validity.hpp"
#include "kinoplan/core/errors.hpp"
#include "kinoplan/core/trajectory.hpp"
#include "kinoplan/sim/integrators.hpp"
#include "kinoplan/sim/simulate.hpp"
#include "kinoplan/systems/integrator_chain.hpp"
#include "kinoplan/systems/unicycle.hpp"
#include "prefix_reference.hpp"

using kinoplan::collision::Footprint;
using kinoplan::collision::PlanarValidityChecker;
using kinoplan::collision::StateBounds;
using kinoplan::collision::World2D;
using kinoplan::systems::Unicycle;
using V2 = Eigen::Vector2d;
using V3 = Eigen::Vector3d;

namespace {

// The pose segment exactly as the checker forms it: p0 + s dp, theta0 + s wrap(dtheta).
V3 pose_on_segment(const V3& a, const V3& b, double s) {
  const V2 dp = b.head<2>() - a.head<2>();
  const double dtheta = kinoplan::wrap_angle(b(2) - a(2));
  return {a(0) + s * dp.x(), a(1) + s * dp.y(), a(2) + s * dtheta};
}

}  // namespace

TEST_CASE("A thin wall between two valid states is caught by segment checking", "[validity]") {
  const Footprint robot = Footprint::box(V2(0.2, 0.1));
  const double tolerance = 0.005;  // below the wall width 0.01
  const V3 x0(0.0, 0.0, 0.3), x1(2.0, 0.0, -0.2);

  // The wall x in [w - 0.005, w + 0.005] at 61 positions w, so that bisection midpoints do not
  // land in it by luck (w = 1 is the first midpoint).
  for (int i = 0; i <= 60; ++i) {
    const double w = 0.4 + 0.02 * i + 0.00123;
    World2D wall;
    wall.add_box(V2(w, 0.0), V2(0.01, 4.0));
    const PlanarValidityChecker<Unicycle> checker(wall, robot, Unicycle(), tolerance);
    // The endpoint-only check sees nothing.
    REQUIRE(checker.is_valid(x0));
    REQUIRE(checker.is_valid(x1));
    CHECK_FALSE(checker.segment_valid(x0, x1));
    CHECK_FALSE(checker.segment_valid(x1, x0));
  }

  // The hard case for sampling: a plate 0.003 thick moving broadside-on (theta = pi / 2, motion
  // along x) overlaps the wall only over 0.013 of its travel; bisection must go below that.
  const Footprint plate = Footprint::box(V2(0.2, 0.003));
  const V3 p0(0.0, 0.0, kinoplan::pi / 2), p1(2.0, 0.0, kinoplan::pi / 2);
  for (int i = 0; i <= 60; ++i) {
    const double w = 0.4 + 0.02 * i + 0.00123;
    World2D wall;
    wall.add_box(V2(w, 0.0), V2(0.01, 4.0));
    const PlanarValidityChecker<Unicycle> checker(wall, plate, Unicycle(), tolerance);
    REQUIRE(checker.is_valid(p0));
    REQUIRE(checker.is_valid(p1));
    CHECK_FALSE(checker.segment_valid(p0, p1));
  }

  // The same wall with a gap of 0.6 around y = 0: the robot (bounding radius < 0.12) passes.
  World2D gap;
  gap.add_box(V2(1.0, 1.15), V2(0.01, 1.7));   // y in [0.3, 2]
  gap.add_box(V2(1.0, -1.15), V2(0.01, 1.7));  // y in [-2, -0.3]
  const PlanarValidityChecker<Unicycle> gap_checker(gap, robot, Unicycle(), tolerance);
  CHECK(gap_checker.segment_valid(x0, x1));
  CHECK(gap_checker.segment_valid(x1, x0));
  // ...but not when the line runs into the wall part: from y = 0 to y = 1 across x = 1.
  CHECK_FALSE(gap_checker.segment_valid(V3(0.0, 0.0, 0.0), V3(2.0, 1.0, 0.0)));
}

TEST_CASE("Clearance of a circle footprint next to a circle obstacle is the analytic distance", "[validity]") {
  World2D world;
  const V2 center(2.0, 1.0);
  world.add_circle(center, 0.5);
  const PlanarValidityChecker<Unicycle> checker(world, Footprint::circle(0.3), Unicycle(), 0.01);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> coord(-3.0, 6.0), angle(-3.0, 3.0);
  int free = 0;
  for (int i = 0; i < 200; ++i) {
    const V3 x(coord(rng), coord(rng), angle(rng));
    const double distance = (x.head<2>() - center).norm() - 0.8;
    if (distance > 0.0) {
      ++free;
      // epsilon(0): Approx's default relative epsilon (~1.2e-5) would otherwise widen the margin.
      CHECK(checker.clearance(x) == Approx(distance).epsilon(0.0).margin(1e-12));
      CHECK(checker.is_valid(x));
    } else {
      CHECK(checker.clearance(x) == 0.0);
      CHECK_FALSE(checker.is_valid(x));
    }
  }
  CHECK(free > 100);
}

TEST_CASE("Segment validity agrees with dense sampling of the pose segment", "[validity]") {
  // The guarantee of validity.hpp, tested as stated. (1) A segment reported invalid has a colliding
  // checked configuration (no false alarms). (2) A segment reported valid has no configuration with
  // a robot point deeper than d = tolerance / 2 inside the obstacles. (2) is tested against the
  // world eroded by d obstacle by obstacle: a disc of radius r - d, a box of size minus 2d, a
  // triangle scaled about its incentre by (rho - d) / rho (rho = inradius: moving the three edges
  // inward by d is that homothety). A robot point inside an eroded obstacle is deeper than d in that
  // obstacle, hence in the union, so no sample of a valid segment may touch the eroded world. The
  // world itself may be grazed: a contact over less than `tolerance` of motion can fall inside an
  // accepted piece. (3) For the disc robot of radius r the class doc's own argument gives more: in
  // an accepted piece the centre stays within d of a collision-free end, so the disc of radius
  // r - d about it is free at every sample of a valid segment.
  const double tolerance = 0.01, d = tolerance / 2;
  // s = k / 2^12 holds every bisection midpoint: a piece [j 2^-l, (j + 1) 2^-l] is split only when
  // M 2^-l > tolerance, so midpoints have denominators 2^(l+1) < 2 M / tolerance, required below
  // to be < 2^12.
  constexpr int samples = 1 << 12;
  const double disc_radius = 0.12;
  const std::vector<V2> ell = {V2(-0.15, -0.1), V2(0.15, -0.1), V2(0.15, 0.0),
                               V2(0.0, 0.0),    V2(0.0, 0.12),  V2(-0.15, 0.12)};
  const std::vector<Footprint> robots = {Footprint::box(V2(0.3, 0.15)), Footprint::circle(disc_radius),
                                         Footprint::polygon(ell), Footprint::box(V2(0.2, 0.003))};
  const Footprint shrunk_disc = Footprint::circle(disc_radius - d);
  auto cross = [](const V2& u, const V2& v) { return u.x() * v.y() - u.y() * v.x(); };
  int total_valid = 0, total_invalid = 0, grazed = 0;
  for (const unsigned seed : {2026u, 7u, 31337u, 4242u}) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    World2D world, eroded;
    for (int i = 0; i < 25; ++i) {
      const V2 c(10 * unit(rng), 10 * unit(rng));
      const double r = 0.05 + 0.3 * unit(rng);
      world.add_circle(c, r);
      eroded.add_circle(c, r - d);
    }
    for (int i = 0; i < 15; ++i) {
      const V2 c(10 * unit(rng), 10 * unit(rng)), size(0.02 + 0.5 * unit(rng), 0.02 + 0.5 * unit(rng));
      const double angle = 6.0 * unit(rng);
      world.add_box(c, size, angle);
      eroded.add_box(c, size - V2::Constant(2 * d), angle);
    }
    for (int i = 0; i < 10; ++i) {
      const V2 c(10 * unit(rng), 10 * unit(rng));
      std::vector<V2> t;
      for (int k = 0; k < 3; ++k) {
        const double a = 2 * kinoplan::pi * (k + 0.6 * unit(rng)) / 3, r = 0.1 + 0.4 * unit(rng);
        t.push_back(c + r * V2(std::cos(a), std::sin(a)));
      }
      // Side lengths opposite each vertex; incentre = their weighted mean, rho = 2 area / perimeter.
      const double l0 = (t[1] - t[2]).norm(), l1 = (t[2] - t[0]).norm(), l2 = (t[0] - t[1]).norm();
      const double rho = std::abs(cross(t[1] - t[0], t[2] - t[0])) / (l0 + l1 + l2);
      if (rho < 2 * d) continue;
      const V2 incentre = (l0 * t[0] + l1 * t[1] + l2 * t[2]) / (l0 + l1 + l2);
      std::vector<V2> e;
      for (const V2& v : t) e.push_back(incentre + (rho - d) / rho * (v - incentre));
      world.add_polygon(t);
      eroded.add_polygon(e);
    }
    // Thin walls, 0.5 to 3 tolerances wide, where the guarantee is sharp: a wall wider than
    // `tolerance` has points deeper than d (its eroded core, width w - 2d) and crossing it must be
    // reported; a narrower one has none (nothing to erode) and may be crossed inside an accepted
    // piece. Random segments of bulky robots almost never graze anything within one accepted
    // piece; a thin plate crossing these walls broadside-on does, and makes the depth check bite
    // (measured: the same test with the checker built at 3 x tolerance fails on 3 segments).
    struct Wall {
      V2 center, size;
      double angle;
    };
    std::vector<Wall> walls;
    for (int i = 0; i < 30; ++i) {
      const V2 c(10 * unit(rng), 10 * unit(rng)), size((0.5 + 2.5 * unit(rng)) * tolerance, 0.5 + 1.5 * unit(rng));
      const double angle = 6.0 * unit(rng);
      world.add_box(c, size, angle);
      if (size.x() > 2 * d) eroded.add_box(c, size - V2::Constant(2 * d), angle);
      walls.push_back({c, size, angle});
    }

    int valid = 0, invalid = 0;
    for (int trial = 0; trial < 240; ++trial) {
      const std::size_t which = static_cast<std::size_t>(trial) % robots.size();
      const Footprint& robot = robots[which];
      const PlanarValidityChecker<Unicycle> checker(world, robot, Unicycle(), tolerance);
      V3 a, b;
      if (which != 3) {  // anywhere, any heading, any turn
        a = V3(10 * unit(rng), 10 * unit(rng), kinoplan::wrap_angle(7 * unit(rng)));
        const double length = 3.0 * unit(rng), heading = 7.0 * unit(rng);
        b = V3(a(0) + length * std::cos(heading), a(1) + length * std::sin(heading),
               kinoplan::wrap_angle(a(2) + (2 * unit(rng) - 1) * kinoplan::pi));
      } else {  // the plate across a thin wall, broadside-on and turning little: the hard case
        const Wall& w = walls[static_cast<std::size_t>(unit(rng) * static_cast<double>(walls.size()))];
        const V2 normal(std::cos(w.angle), std::sin(w.angle)), along(-normal.y(), normal.x());
        const V2 mid = w.center + (unit(rng) - 0.5) * 0.8 * w.size.y() * along;
        const V2 p0 = mid - (0.05 + 0.5 * unit(rng)) * normal, p1 = mid + (0.05 + 0.5 * unit(rng)) * normal;
        const double theta = w.angle + kinoplan::pi / 2 + 0.2 * (unit(rng) - 0.5);
        a = V3(p0.x(), p0.y(), kinoplan::wrap_angle(theta));
        b = V3(p1.x(), p1.y(), kinoplan::wrap_angle(theta + 0.1 * (unit(rng) - 0.5)));
      }
      if (!checker.is_valid(a) || !checker.is_valid(b)) continue;
      const double motion = (b.head<2>() - a.head<2>()).norm() +
                            robot.bounding_radius() * std::abs(kinoplan::wrap_angle(b(2) - a(2)));
      REQUIRE(2 * motion / tolerance < samples);
      bool dense = false, deep = false, disc_overlap = false;
      for (int k = 0; k <= samples; ++k) {
        const V3 pose = pose_on_segment(a, b, static_cast<double>(k) / samples);
        if (!world.collides(robot, pose)) continue;  // the eroded obstacles lie inside the world's
        dense = true;
        deep = deep || eroded.collides(robot, pose);
        if (which == 1) disc_overlap = disc_overlap || world.collides(shrunk_disc, pose);
      }
      INFO("seed " << seed << " trial " << trial << " robot " << which);
      if (checker.segment_valid(a, b)) {
        ++valid;
        grazed += dense;
        CHECK_FALSE(deep);
        CHECK_FALSE(disc_overlap);
      } else {
        ++invalid;
        CHECK(dense);
      }
    }
    // Both outcomes occur for every seed, so neither branch above is vacuous.
    INFO("seed " << seed << ": valid " << valid << ", invalid " << invalid);
    CHECK(valid > 20);
    CHECK(invalid > 10);
    total_valid += valid;
    total_invalid += invalid;
  }
  INFO("valid " << total_valid << ", invalid " << total_invalid << ", valid but grazing " << grazed);
  CHECK(total_valid > 100);
}

TEST_CASE("trajectory_valid finds the contact time of a straight drive into a wall", "[validity]") {
  const Unicycle car;
  World2D world;
  world.add_box(V2(3.25, 0.0), V2(0.5, 4.0));  // the wall face is x = 3
  const Footprint robot = Footprint::box(V2(0.4, 0.2));  // front at x + 0.2 when theta = 0
  const double tolerance = 0.001;
  const PlanarValidityChecker<Unicycle> checker(world, robot, car, tolerance);

  const double speed = 0.8, x_start = 0.5;
  kinoplan::ActionTrajectory<2> actions;
  actions.append(Eigen::Vector2d(speed, 0.0), 5.0);
  kinoplan::RK4 rk4;
  const double step = 0.1;
  const auto trajectory = kinoplan::simulate(car, V3(x_start, 0.0, 0.0), actions, rk4, step);
  const auto result = checker.trajectory_valid(trajectory);
  REQUIRE_FALSE(result.valid);
  // First contact: x_start + speed t + 0.2 = 3.
  const double contact = (3.0 - 0.2 - x_start) / speed;
  CHECK(result.first_invalid_time >= contact - 1e-9);
  CHECK(result.first_invalid_time <= contact + step);
  // Sharper, as documented: within one accepted piece (motion <= tolerance) of the contact.
  CHECK(result.first_invalid_time <= contact + tolerance / speed + 1e-9);

  // Stopping short of the wall is valid: 2 s at 0.8 from x = 0.5 ends with the front at 2.3.
  kinoplan::ActionTrajectory<2> short_actions;
  short_actions.append(Eigen::Vector2d(speed, 0.0), 2.0);
  const auto short_trajectory = kinoplan::simulate(car, V3(x_start, 0.0, 0.0), short_actions, rk4, step);
  const auto short_result = checker.trajectory_valid(short_trajectory);
  CHECK(short_result.valid);
  CHECK(std::isnan(short_result.first_invalid_time));
}

TEST_CASE("Bounds and the stopping-distance phase constraint of Example 14.1", "[validity]") {
  // A double integrator in three coordinates (x, y, theta); state (q, q').
  using Chain = kinoplan::systems::IntegratorChain<2, 3>;
  using State = Chain::State;
  const double a_max = 1.0, wall = 5.0;
  const Chain chain(2, 3, a_max);
  World2D world;
  world.add_box(V2(wall + 0.5, 0.0), V2(1.0, 10.0));  // the wall occupies x >= 5
  StateBounds bounds{Eigen::VectorXd::Constant(6, -1e9), Eigen::VectorXd::Constant(6, 1e9)};
  bounds.lower(4) = -2.0;  // |y'| <= 2
  bounds.upper(4) = 2.0;
  // Example 14.1: a state from which full braking still stops before the wall, for a point robot.
  auto stopping = [=](const State& x) { return x(0) + x(3) * std::abs(x(3)) / (2.0 * a_max) - wall; };
  const PlanarValidityChecker<Chain> checker(world, Footprint::circle(0.01), chain, 0.01, bounds,
                                             {stopping});

  State x;
  x << 2.0, 0.0, 0.0, 1.5, 1.9, 0.0;
  CHECK(checker.is_valid(x));
  x(4) = 2.1;  // outside the velocity bound
  CHECK_FALSE(checker.is_valid(x));
  x(4) = -2.1;
  CHECK_FALSE(checker.is_valid(x));
  // Closed bounds up to rounding: a speed that reaches 2 exactly in exact arithmetic may land an
  // ulp beyond it (e.g. 40 RK4 steps of 0.05 s at 1 m/s^2); it stays valid, 1e-9 beyond does not.
  double speed = 0.0;
  for (int k = 0; k < 40; ++k) speed += 0.05 * a_max;
  x(4) = speed;
  CHECK(checker.is_valid(x));
  x(4) = std::nextafter(std::nextafter(2.0, 3.0), 3.0);
  CHECK(checker.is_valid(x));
  x(4) = -x(4);
  CHECK(checker.is_valid(x));
  x(4) = 2.0 + 1e-9;
  CHECK_FALSE(checker.is_valid(x));
  x(4) = 0.0;

  // Independently of the formula: brake at -a_max by simulation (RK4 is exact for this quadratic
  // motion) until the velocity reaches 0, and compare where the point stops with the wall.
  kinoplan::RK4 rk4;
  int accepted = 0, rejected = 0;
  for (double v = -4.0; v <= 4.0; v += 0.37) {
    for (double q = -1.0; q < wall - 0.02; q += 0.41) {
      x << q, 0.0, 0.0, v, 0.0, 0.0;
      const double stop_time = std::abs(v) / a_max;
      double stop_position = q;
      if (stop_time > 0) {
        kinoplan::ActionTrajectory<3> brake;
        brake.append(Eigen::Vector3d(v > 0 ? -a_max : a_max, 0.0, 0.0), stop_time);
        stop_position = kinoplan::simulate(chain, x, brake, rk4, 0.01).final_state()(0);
      }
      const bool stops_before_wall = stop_position <= wall;
      if (std::abs(stop_position - wall) < 1e-9) continue;  // undecidable at rounding level
      CHECK(checker.is_valid(x) == stops_before_wall);
      (stops_before_wall ? accepted : rejected)++;
    }
  }
  CHECK(accepted > 20);
  CHECK(rejected > 20);
  // At rest just before the wall: the constraint holds, the collision check rejects.
  x << wall - 0.005, 0.0, 0.0, 0.0, 0.0, 0.0;  // footprint radius 0.01 reaches into the wall
  CHECK(stopping(x) <= 0.0);
  CHECK_FALSE(checker.is_valid(x));
}

TEST_CASE("PlanarValidityChecker rejects bad input naming the argument", "[validity]") {
  World2D world;
  world.add_circle(V2(5.0, 5.0), 1.0);
  const Footprint robot = Footprint::circle(0.2);
  using Catch::Matchers::Contains;
  CHECK_THROWS_AS(PlanarValidityChecker<Unicycle>(world, robot, Unicycle(), 0.0), kinoplan::invalid_argument);
  CHECK_THROWS_WITH(PlanarValidityChecker<Unicycle>(world, robot, Unicycle(), -1.0), Contains("tolerance"));
  CHECK_THROWS_WITH(PlanarValidityChecker<Unicycle>(world, robot, Unicycle(), std::nan("")),
                    Contains("tolerance"));
  StateBounds crossed{Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, -1, 1)};
  CHECK_THROWS_WITH(PlanarValidityChecker<Unicycle>(world, robot, Unicycle(), 0.1, crossed),
                    Contains("bounds") && Contains("entry 1"));
  StateBounds short_bounds{Eigen::Vector2d(0, 0), Eigen::Vector2d(1, 1)};
  CHECK_THROWS_WITH(PlanarValidityChecker<Unicycle>(world, robot, Unicycle(), 0.1, short_bounds),
                    Contains("bounds.lower"));
  CHECK_THROWS_WITH(PlanarValidityChecker<Unicycle>(world, robot, Unicycle(), 0.1, std::nullopt,
                                                    {PlanarValidityChecker<Unicycle>::Constraint()}),
                    Contains("phase_constraints[0]"));

  const PlanarValidityChecker<Unicycle> checker(world, robot, Unicycle(), 0.1);
  const V3 nan_state(0.0, std::nan(""), 0.0);
  CHECK_THROWS_AS(checker.is_valid(nan_state), kinoplan::invalid_argument);
  CHECK_THROWS_WITH(checker.clearance(nan_state), Contains("x must be finite"));
  CHECK_THROWS_WITH(checker.segment_valid(V3(0, 0, 0), nan_state), Contains("x1"));
  CHECK_THROWS_WITH(checker.segment_valid(nan_state, V3(0, 0, 0)), Contains("x0"));
  CHECK_THROWS_WITH(checker.trajectory_valid(kinoplan::StateTrajectory<3, 2>()), Contains("empty"));

  // Wrong dimension, with a dynamic-size system.
  using DynChain = kinoplan::systems::IntegratorChain<>;
  const PlanarValidityChecker<DynChain> dyn(world, robot, DynChain(2, 3), 0.1);
  CHECK_THROWS_WITH(dyn.is_valid(Eigen::VectorXd::Zero(5)), Contains("x has dimension 5"));
  CHECK(dyn.is_valid(Eigen::VectorXd::Zero(6)));
  kinoplan::StateTrajectory<Eigen::Dynamic, Eigen::Dynamic> wrong;
  wrong.push_back(0.0, Eigen::VectorXd::Zero(6), Eigen::VectorXd::Zero(3));
  wrong.push_back(1.0, Eigen::VectorXd::Zero(5), Eigen::VectorXd::Zero(3));
  CHECK_THROWS_WITH(dyn.trajectory_valid(wrong), Contains("trajectory state 1 has dimension 5"));
  CHECK_THROWS_WITH(checker.satisfies_constraints(nan_state), Contains("x must be finite"));
  // A configuration of fewer than 3 coordinates is refused.
  const PlanarValidityChecker<DynChain> flat(world, robot, DynChain(2, 2), 0.1);
  CHECK_THROWS_WITH(flat.is_valid(Eigen::VectorXd::Zero(4)), Contains("at least 3"));
}

TEST_CASE("valid_prefix equals segment_valid step by step along random paths", "[validity]") {
  // PlanarValidityChecker::valid_prefix shares each state's clearance between the two segments
  // meeting there; its answer must be that of segment_valid applied to each segment in turn.
  const double tolerance = 0.01;
  std::mt19937 rng(99);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  World2D world;
  for (int i = 0; i < 40; ++i) world.add_circle(V2(10 * unit(rng), 10 * unit(rng)), 0.05 + 0.4 * unit(rng));
  for (int i = 0; i < 30; ++i)
    world.add_box(V2(10 * unit(rng), 10 * unit(rng)), V2(0.005 + 0.6 * unit(rng), 0.02 + 0.8 * unit(rng)), 6 * unit(rng));
  const std::vector<Footprint> robots = {Footprint::box(V2(0.4, 0.2)), Footprint::circle(0.15)};
  int full = 0, cut = 0, invalid_start = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    const PlanarValidityChecker<Unicycle> checker(world, robots[static_cast<std::size_t>(trial % 2)], Unicycle(),
                                                  tolerance);
    std::vector<V3> path{V3(10 * unit(rng), 10 * unit(rng), kinoplan::wrap_angle(7 * unit(rng)))};
    const double step = 0.02 + 0.3 * unit(rng), turn = 0.4 * (unit(rng) - 0.5);
    for (int k = 1; k <= 10; ++k) {
      const V3& p = path.back();
      path.push_back(V3(p(0) + step * std::cos(p(2)), p(1) + step * std::sin(p(2)), kinoplan::wrap_angle(p(2) + turn)));
    }
    const int expected = prefix_reference::expected_and_count(checker, path, full, cut, invalid_start);
    INFO("trial " << trial);
    REQUIRE(checker.valid_prefix(path.data(), 10) == expected);
  }
  // Every case occurs often.
  REQUIRE(full > 300);
  REQUIRE(cut > 300);
  REQUIRE(invalid_start > 100);
  const PlanarValidityChecker<Unicycle> checker(world, robots[0], Unicycle(), tolerance);
  const V3 nan(std::nan(""), 0.0, 0.0);
  CHECK_THROWS_WITH(checker.valid_prefix(&nan, 0), Catch::Contains("x[0]"));
  const V3 start(0.0, 0.0, 0.0);
  CHECK_THROWS_WITH(checker.valid_prefix(&start, -1), Catch::Contains("n must be non-negative"));
}
