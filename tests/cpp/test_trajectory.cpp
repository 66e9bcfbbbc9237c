// Action and state trajectories.
#include <catch2/catch.hpp>

#include <kinoplan/kinoplan.hpp>

using namespace kinoplan;

TEST_CASE("action trajectory: segments action_at termination reversal", "[trajectory]") {
  ActionTrajectory<2> u;
  u.append(Eigen::Vector2d(1, 0), 0.5);
  u.append(Eigen::Vector2d(0, 1), 1.5);
  CHECK(u.duration() == 2.0);
  CHECK(u.action_at(0.0) == Eigen::Vector2d(1, 0));
  CHECK(u.action_at(0.4999) == Eigen::Vector2d(1, 0));
  CHECK(u.action_at(0.5) == Eigen::Vector2d(0, 1));
  CHECK(u.terminated_at(2.0));
  CHECK_FALSE(u.terminated_at(1.99));
  CHECK_THROWS_AS(u.action_at(2.0), std::invalid_argument);
  const auto r = u.reversed();
  CHECK(r.segments().front().action == Eigen::Vector2d(0, 1));
  CHECK(r.segments().front().duration == 1.5);
  ActionTrajectory<2> both = u;
  both.append(r);
  CHECK(both.size() == 4);
  CHECK(both.duration() == 4.0);
}

TEST_CASE("state trajectory samples and interpolates along the geodesic", "[trajectory]") {
  systems::Unicycle unicycle;
  ActionTrajectory<2> u;
  u.append(Eigen::Vector2d(1, 0.5), 1.0);
  u.append(Eigen::Vector2d(-0.5, -1.0), 0.25);
  RK4 rk4;
  const auto traj = simulate(unicycle, Eigen::Vector3d(0, 0, 3.1), u, rk4, 0.1);
  REQUIRE(traj.size() == 1 + 10 + 3);  // ceil(0.25 / 0.1) = 3 substeps of 1/12
  CHECK(traj.times()[10] == Approx(1.0));
  CHECK(traj.times()[11] == Approx(1.0 + 0.25 / 3));
  CHECK(traj.times().back() == Approx(1.25));
  CHECK(traj.actions()[9] == Eigen::Vector2d(1, 0.5));
  CHECK(traj.actions()[10] == Eigen::Vector2d(-0.5, -1.0));
  // theta crosses pi during the first segment; interpolation between samples must not swing
  // through zero.
  const auto mid = traj.at(0.15);
  CHECK(std::abs(mid(2)) > 3.0);
  CHECK((traj.at(1.25) - traj.final_state()).norm() < 1e-12);
  CHECK_THROWS_AS(traj.at(1.3), std::invalid_argument);
}
