// Goal regions: metric balls and per-coordinate boxes, checked on hand-computed cases (angle wrap
// at +-pi, quaternion sign, free coordinates, weights) and against bad input.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

#include "kinoplan/core/errors.hpp"
#include "kinoplan/core/goal.hpp"
#include "kinoplan/core/topology.hpp"

using kinoplan::Goal;
using kinoplan::pi;
using kinoplan::Topology;
using V3 = Eigen::Vector3d;
using V4 = Eigen::Vector4d;
using Catch::Matchers::Contains;

namespace {

// (x, y, theta): theta an angle.
Topology planar() {
  Topology t(3);
  t.set_angle(2);
  return t;
}

Topology quaternion_only() {
  Topology t(4);
  t.set_quaternion(0);
  return t;
}

const double inf = std::numeric_limits<double>::infinity();

}  // namespace

TEST_CASE("A goal ball measures distance the short way round", "[goal]") {
  const Goal goal = Goal::ball(V3(1.0, 2.0, 3.0), 0.5, planar());
  CHECK(goal.kind() == Goal::Kind::ball);
  CHECK(goal.radius() == 0.5);
  CHECK_FALSE(goal.tolerance().has_value());
  CHECK(goal.center() == V3(1.0, 2.0, 3.0));
  // theta = -3 is 2 pi - 6 = 0.283 from 3 across +-pi (6 the long way).
  CHECK(goal.contains(V3(1.0, 2.0, -3.0)));
  CHECK(goal.distance(V3(1.0, 2.0, -3.0)) == 0.0);
  // 0.3, 0.4 away in the plane: at distance 0.5 + 0.283^2 ... sqrt(0.25 + (2 pi - 6)^2) > 0.5.
  const double d = std::sqrt(0.09 + 0.16 + std::pow(2 * pi - 6.0, 2));
  CHECK_FALSE(goal.contains(V3(1.3, 2.4, -3.0)));
  CHECK(goal.distance(V3(1.3, 2.4, -3.0)) == Approx(d - 0.5).epsilon(1e-12));
  // 0.6, 0.8 away: distance 1, 0.5 beyond the radius.
  CHECK(goal.distance(V3(1.6, 2.8, 3.0)) == Approx(0.5).epsilon(1e-12));
  CHECK(goal.contains(V3(1.2, 2.0, 3.0)));

  // The centre's angle at pi: -pi + 0.1 is 0.1 away.
  const Goal at_pi = Goal::ball(V3(0.0, 0.0, pi), 0.15, planar());
  CHECK(at_pi.contains(V3(0.0, 0.0, -pi + 0.1)));
  CHECK(at_pi.contains(V3(0.0, 0.0, pi - 0.1)));
  CHECK_FALSE(at_pi.contains(V3(0.0, 0.0, -pi + 0.2)));
  CHECK(at_pi.distance(V3(0.0, 0.0, -pi + 0.2)) == Approx(0.05).epsilon(1e-9));

  // Weights of the topology scale the distance: theta weighted by 2.
  Topology weighted = planar();
  weighted.set_weight(2, 2.0);
  const Goal heavy = Goal::ball(V3(0.0, 0.0, 3.0), 0.5, weighted);
  CHECK(heavy.contains(V3(0.0, 0.0, 3.2)));    // 2 * 0.2 = 0.4
  CHECK_FALSE(heavy.contains(V3(0.0, 0.0, -3.0)));  // 2 * 0.283 = 0.566
  CHECK(heavy.distance(V3(0.0, 0.0, -3.0)) == Approx(2 * (2 * pi - 6.0) - 0.5).epsilon(1e-12));

  // Quaternions: q and -q are one orientation; distance is the rotation angle.
  const Goal turn = Goal::ball(V4(1.0, 0.0, 0.0, 0.0), 0.3, quaternion_only());
  CHECK(turn.contains(V4(-std::cos(0.1), -std::sin(0.1), 0.0, 0.0)));  // rotation by 0.2 about x
  CHECK_FALSE(turn.contains(V4(std::cos(0.2), 0.0, std::sin(0.2), 0.0)));  // 0.4 about y
  CHECK(turn.distance(V4(-std::cos(0.2), 0.0, 0.0, -std::sin(0.2))) == Approx(0.1).epsilon(1e-9));
}

TEST_CASE("A goal box compares each coordinate, angles on the circle", "[goal]") {
  // x within 1, y free, theta within 0.1 of pi - 0.05.
  const Goal goal = Goal::box(V3(0.0, 0.0, pi - 0.05), V3(1.0, inf, 0.1), planar());
  CHECK(goal.kind() == Goal::Kind::box);
  CHECK_FALSE(goal.radius().has_value());
  REQUIRE(goal.tolerance().has_value());
  CHECK(*goal.tolerance() == V3(1.0, inf, 0.1));
  // -pi + 0.04 is 0.09 from pi - 0.05 across pi; y = 1e6 is free.
  CHECK(goal.contains(V3(0.5, 1e6, -pi + 0.04)));
  CHECK(goal.distance(V3(0.5, 1e6, -pi + 0.04)) == 0.0);
  CHECK(goal.contains(V3(-1.0, -1e300, pi - 0.14)));
  // -pi + 0.06 is 0.11 away: 0.01 beyond.
  CHECK_FALSE(goal.contains(V3(0.5, 0.0, -pi + 0.06)));
  CHECK(goal.distance(V3(0.5, 0.0, -pi + 0.06)) == Approx(0.01).epsilon(1e-9));
  // The largest excess counts: x 0.2 beyond, theta 0.01 beyond.
  CHECK(goal.distance(V3(1.2, 0.0, -pi + 0.06)) == Approx(0.2).epsilon(1e-12));
  CHECK(goal.distance(V3(-2.5, 5.0, pi - 0.05)) == Approx(1.5).epsilon(1e-15));
  // theta 0.3 the other way: 0.2 beyond; no long-way-round confusion.
  CHECK(goal.distance(V3(0.0, 0.0, pi - 0.35)) == Approx(0.2).epsilon(1e-12));

  // Zero tolerance: that coordinate must match exactly.
  const Goal exact = Goal::box(V3(1.0, 2.0, 0.0), V3(0.0, 0.5, inf), planar());
  CHECK(exact.contains(V3(1.0, 2.5, 2.0)));
  CHECK_FALSE(exact.contains(V3(1.0 + 1e-9, 2.0, 0.0)));
  CHECK(exact.distance(V3(1.5, 2.0, 0.0)) == Approx(0.5).epsilon(1e-15));

  // Weights do not enter a box.
  Topology weighted = planar();
  weighted.set_weight(0, 10.0);
  CHECK(Goal::box(V3(0.0, 0.0, 0.0), V3(1.0, 1.0, 1.0), weighted).distance(V3(1.5, 0.0, 0.0)) ==
        Approx(0.5).epsilon(1e-15));

  // NaN is never inside.
  CHECK_FALSE(goal.contains(V3(std::nan(""), 0.0, pi)));
  CHECK(std::isnan(goal.distance(V3(std::nan(""), 0.0, pi))));
  CHECK_FALSE(Goal::ball(V3(0.0, 0.0, 0.0), 1.0, planar()).contains(V3(0.0, 0.0, std::nan(""))));
}

TEST_CASE("A goal box compares quaternion blocks up to sign", "[goal]") {
  const V4 tolerance(0.1, 0.2, 0.2, 0.2);
  const Goal goal = Goal::box(V4(1.0, 0.0, 0.0, 0.0), tolerance, quaternion_only());
  // -x = (0.99, -0.1, 0, 0) lies within the tolerances; x itself is 1.99 away in a.
  CHECK(goal.contains(V4(-0.99, 0.1, 0.0, 0.0)));
  CHECK(goal.contains(V4(0.99, 0.1, 0.0, 0.0)));
  CHECK(goal.distance(V4(-0.99, 0.1, 0.0, 0.0)) == 0.0);
  // -x = (0.9, -0.3, 0, 0): a exactly at its tolerance, b 0.1 beyond; with +x, a is 1.9 beyond.
  CHECK_FALSE(goal.contains(V4(-0.9, 0.3, 0.0, 0.0)));
  CHECK(goal.distance(V4(-0.9, 0.3, 0.0, 0.0)) == Approx(0.1).epsilon(1e-12));
  CHECK(goal.distance(V4(0.9, 0.3, 0.0, 0.0)) == Approx(0.1).epsilon(1e-12));
  // Neither sign fits: (0, 0, 0, 1) is 1 from a = +-1 in a (0.9 beyond) and 1 in d (0.8 beyond).
  CHECK(goal.distance(V4(0.0, 0.0, 0.0, 1.0)) == Approx(0.9).epsilon(1e-12));

  // A quaternion block after real coordinates: (x, y, z, a, b, c, d).
  Topology body(7);
  body.set_quaternion(3);
  Eigen::VectorXd center(7), tol(7), x(7);
  center << 1.0, 2.0, 3.0, 0.0, 0.0, 0.0, 1.0;
  tol << 0.5, 0.5, 0.5, 0.1, 0.1, 0.1, 0.1;
  const Goal pose = Goal::box(center, tol, body);
  x << 1.2, 2.0, 3.4, 0.05, 0.0, 0.0, -0.99;  // the block's negative fits
  CHECK(pose.contains(x));
  x(0) = 1.6;
  CHECK(pose.distance(x) == Approx(0.1).epsilon(1e-12));
}

TEST_CASE("Goal rejects bad input naming the argument", "[goal]") {
  CHECK_THROWS_AS(Goal::ball(Eigen::Vector2d(0.0, 0.0), 1.0, planar()), kinoplan::invalid_argument);
  CHECK_THROWS_WITH(Goal::ball(Eigen::Vector2d(0.0, 0.0), 1.0, planar()),
                    Contains("Goal") && Contains("center has dimension 2"));
  CHECK_THROWS_WITH(Goal::ball(V3(0.0, std::nan(""), 0.0), 1.0, planar()), Contains("Goal: center must be finite"));
  CHECK_THROWS_WITH(Goal::ball(V3(0.0, inf, 0.0), 1.0, planar()), Contains("center must be finite"));
  for (const double radius : {0.0, -1.0, inf, std::nan("")})
    CHECK_THROWS_WITH(Goal::ball(V3::Zero(), radius, planar()), Contains("Goal: radius"));
  CHECK_THROWS_WITH(Goal::box(V3::Zero(), V3(1.0, -0.1, 1.0), planar()),
                    Contains("Goal: tolerance") && Contains("entry 1"));
  CHECK_THROWS_WITH(Goal::box(V3::Zero(), V3(1.0, 1.0, std::nan("")), planar()),
                    Contains("Goal: tolerance") && Contains("entry 2"));
  CHECK_THROWS_WITH(Goal::box(V3::Zero(), Eigen::Vector2d(1.0, 1.0), planar()), Contains("tolerance has dimension 2"));
  CHECK_THROWS_WITH(Goal::ball(V4::Zero(), 0.1, quaternion_only()), Contains("zero quaternion block"));
  const Goal goal = Goal::ball(V3::Zero(), 1.0, planar());
  CHECK_THROWS_WITH(goal.contains(V4::Zero()), Contains("Goal::contains: x has dimension 4"));
  CHECK_THROWS_WITH(goal.distance(Eigen::Vector2d::Zero()), Contains("Goal::distance: x has dimension 2"));
}
