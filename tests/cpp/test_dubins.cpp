// Dubins curves (Section 15.3.1) against geometry, OMPL's DubinsStateSpace, and the structure of
// (15.45).

#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <iostream>
#include <map>
#include <string>
#include <vector>

#include <ompl/base/spaces/DubinsStateSpace.h>

#include <kinoplan/curves/dubins.hpp>
#include <kinoplan/sim/simulate.hpp>

#include "curve_test_support.hpp"
#include "ompl_distance.hpp"
#include "sanitizer_scale.hpp"

using namespace kinoplan;
using curves::Pose;

namespace {

using OmplDubins = curve_test::OmplDistance<ompl::base::DubinsStateSpace>;

/// Configurations where closed forms are fragile: coincident, quarter and half turns, goals on
/// the turning circles, headings at +-pi, displacements of 1e-12.
std::vector<std::pair<Pose, Pose>> degenerate_queries(double rho) {
  std::vector<std::pair<Pose, Pose>> out;
  const double h = kinoplan::pi / 2, tiny = 1e-12;
  const Pose origin(0.0, 0.0, 0.0);
  const std::vector<Pose> goals{
      origin,                          // coincident
      {0.0, 0.0, tiny},                // coincident up to 1e-12 in heading
      {tiny, 0.0, 0.0},                // a hair ahead
      {3.0 * rho, 0.0, 0.0},           // straight ahead
      {-3.0 * rho, 0.0, 0.0},          // straight behind
      {rho, rho, h},                   // quarter turn left
      {rho, -rho, -h},                 // quarter turn right
      {0.0, 2.0 * rho, kinoplan::pi},  // half turn left
      {0.0, -2.0 * rho, -kinoplan::pi},
      {0.0, 2.0 * rho, -kinoplan::pi},  // the same heading written as -pi
      {rho * std::sin(1.0), rho * (1.0 - std::cos(1.0)), 1.0},  // on the left circle
      {0.0, 0.0, kinoplan::pi},                                 // turn on the spot
      {0.0, 0.0, kinoplan::pi - tiny},
      {2.0 * rho, 0.0, kinoplan::pi},
      {4.0 * rho, 0.0, 0.0},  // CCC feasibility boundary
      {rho, rho, h + tiny},
      {rho, rho, h - tiny},
      {0.0, 2.0 * rho, 0.0},  // beside, parallel
      {1e6 * rho, 0.0, 0.0},  // far
  };
  for (const Pose& g : goals) {
    out.emplace_back(origin, g);
    // The same query seen from a rotated and shifted start, and with headings near +-pi.
    const double angle = 3.0;
    const Pose start(5.0, -2.0, angle);
    const double c = std::cos(angle), s = std::sin(angle);
    out.emplace_back(start, Pose(5.0 + c * g(0) - s * g(1), -2.0 + s * g(0) + c * g(1), wrap_angle(angle + g(2))));
  }
  return out;
}

/// The check of one answer: the path reaches the goal and its parameters lie where (15.45) says.
void check_path(const curves::CurvePath& path, const Pose& q0, const Pose& q1, double rho) {
  INFO("query " << q0.transpose() << " -> " << q1.transpose() << " word " << path.word());
  REQUIRE(curve_test::pose_error(path.endpoint(), q1, rho) <= 1e-9 * rho);
  for (const curves::Segment& seg : path.segments()) {
    REQUIRE(seg.amount >= 0.0);
    REQUIRE(seg.gear == 1);
    if (seg.letter != 'S') REQUIRE(seg.amount <= 2.0 * kinoplan::pi);
  }
}

}  // namespace

TEST_CASE("Dubins: simple cases have their geometric lengths", "[dubins]") {
  const double rho = 1.7;
  const Pose o(0.0, 0.0, 0.0);
  CHECK(curves::dubins_distance(o, o, rho) == 0.0);
  CHECK(curves::dubins_distance(o, Pose(5.0, 0.0, 0.0), rho) == Approx(5.0));
  CHECK(curves::dubins_distance(o, Pose(rho, rho, kinoplan::pi / 2), rho) == Approx(kinoplan::pi / 2 * rho));
  CHECK(curves::dubins_distance(o, Pose(0.0, -2 * rho, kinoplan::pi), rho) == Approx(kinoplan::pi * rho));
  // Quarter turn then straight: L_{pi/2} S_2.
  const auto path = curves::dubins(o, Pose(rho, rho + 2.0, kinoplan::pi / 2), rho);
  CHECK((path.word() == "LSL" || path.word() == "LSR"));  // tie: the last turn is 0
  CHECK(path.length() == Approx(kinoplan::pi / 2 * rho + 2.0));
  // The car cannot move sideways: a goal straight beside it needs more than a half circle.
  CHECK(curves::dubins_distance(o, Pose(0.0, 2.0 * rho, 0.0), rho) > kinoplan::pi * rho);
  // Backing up is impossible: the goal 1 behind costs a loop.
  CHECK(curves::dubins_distance(o, Pose(-1.0, 0.0, 0.0), rho) > 2.0 * kinoplan::pi * rho);
}

TEST_CASE("Dubins: 10^6 random queries reach the goal and never lose to OMPL", "[dubins]") {
  curve_test::RandomPoses poses(20261213, 6.0);
  long ours_shorter = 0, total = 0;
  double worst_excess = 0.0;
  std::map<std::string, long> optimal_words;
  for (const double rho : {1.0, 0.35, 2.5}) {
    OmplDubins ompl(rho);
    const int queries = (rho == 1.0 ? 600000 : 200000) / test_scale::query_divisor;
    for (int i = 0; i < queries; ++i) {
      const Pose q0 = poses(), q1 = poses();
      const auto path = curves::dubins(q0, q1, rho);
      check_path(path, q0, q1, rho);
      const double ours = path.length(), theirs = ompl.distance(q0, q1);
      REQUIRE(curves::dubins_distance(q0, q1, rho) == Approx(ours).epsilon(1e-14));
      REQUIRE(ours >= std::hypot(q1(0) - q0(0), q1(1) - q0(1)) - 1e-12 * rho);
      worst_excess = std::max(worst_excess, ours - theirs);
      REQUIRE(ours <= theirs + 1e-9 * rho);
      if (ours < theirs - 1e-9 * rho) ++ours_shorter;  // valid: check_path passed
      ++optimal_words[path.word()];
      ++total;
    }
  }
  std::cout << "dubins: " << total << " random queries, ours shorter than OMPL by > 1e-9 rho in " << ours_shorter
            << ", largest excess over OMPL " << worst_excess << "; optimal words:";
  for (const auto& [word, count] : optimal_words) std::cout << ' ' << word << '=' << count;
  std::cout << "\n";
  CHECK(optimal_words.size() == 6);  // every word of (15.44) is optimal somewhere
}

TEST_CASE("Dubins: every feasible word reaches the goal and the middle turn of CCC exceeds pi", "[dubins]") {
  curve_test::RandomPoses poses(7, 3.0);
  for (int i = 0; i < 100000; ++i) {
    const Pose q0 = poses(), q1 = poses();
    const auto all = curves::dubins_all(q0, q1, 1.0);
    REQUIRE(all.size() >= 2);  // LSL and RSR always exist; LSR, RSL, CCC depend on the circles
    for (int k = 0; k < all.size(); ++k) {
      check_path(all[k], q0, q1, 1.0);
      if (k > 0) REQUIRE(all[k - 1].length() <= all[k].length());
    }
    const auto& best = all[0];
    // (15.45): when CCC is shortest its middle turn lies in (pi, 2 pi).
    if (best.word()[1] != 'S') REQUIRE(best.segment(1).amount > kinoplan::pi - 1e-9);
    REQUIRE(curves::dubins(q0, q1, 1.0).length() == Approx(best.length()).epsilon(1e-14));
  }
}

TEST_CASE("Dubins: degenerate configurations", "[dubins]") {
  for (const double rho : {1.0, 0.01, 100.0}) {
    OmplDubins ompl(rho);
    for (const auto& [q0, q1] : degenerate_queries(rho)) {
      const auto path = curves::dubins(q0, q1, rho);
      check_path(path, q0, q1, rho);
      for (const auto& other : curves::dubins_all(q0, q1, rho)) check_path(other, q0, q1, rho);
      INFO("query " << q0.transpose() << " -> " << q1.transpose() << " word " << path.word() << " length "
                    << path.length() << " OMPL " << ompl.distance(q0, q1));
      CHECK(path.length() <= ompl.distance(q0, q1) + 1e-9 * rho);
    }
  }
  // Exact answers where the closed forms are at a boundary.
  const Pose o = Pose::Zero();
  CHECK(curves::dubins(o, Pose(1.0, 1.0, kinoplan::pi / 2), 1.0).length() == Approx(kinoplan::pi / 2));
  CHECK(curves::dubins(o, Pose(0.0, 2.0, -kinoplan::pi), 1.0).length() == Approx(kinoplan::pi));
  CHECK(curves::dubins(o, Pose(1e-12, 0.0, 0.0), 1.0).length() == Approx(1e-12).margin(1e-15));
}

TEST_CASE("Dubins: the controls drive the Dubins car to the goal", "[dubins]") {
  curve_test::RandomPoses poses(99, 4.0);
  for (int i = 0; i < 200; ++i) {
    const Pose q0 = poses(), q1 = poses();
    const double rho = 0.8;
    const auto path = curves::dubins(q0, q1, rho);
    const auto car = path.matching_car();
    const auto trajectory = simulate_named(car, q0, path.controls(), "rk4", 2e-3);
    REQUIRE(curve_test::pose_error(trajectory.final_state(), q1, rho) <= 1e-9 * rho);
  }
}

TEST_CASE("Dubins: reflection swaps L and R and keeps the length", "[dubins]") {
  curve_test::RandomPoses poses(3, 4.0);
  for (int i = 0; i < 20000; ++i) {
    const Pose g = poses();
    const Pose mirrored(g(0), -g(1), -g(2));
    const auto a = curves::dubins(Pose::Zero(), g, 1.0), b = curves::dubins(Pose::Zero(), mirrored, 1.0);
    REQUIRE(a.length() == Approx(b.length()).epsilon(1e-12));
  }
}

TEST_CASE("Dubins: bad input", "[dubins][errors]") {
  const Pose o = Pose::Zero();
  CHECK_THROWS_WITH(curves::dubins(o, o, 0.0), Catch::Contains("radius must be positive"));
  CHECK_THROWS_WITH(curves::dubins(o, o, -1.0), Catch::Contains("radius"));
  CHECK_THROWS_WITH(curves::dubins_distance(Pose(std::nan(""), 0, 0), o, 1.0), Catch::Contains("q0"));
  CHECK_THROWS_WITH(curves::dubins_all(o, Pose(0, HUGE_VAL, 0), 1.0), Catch::Contains("q1"));
}
