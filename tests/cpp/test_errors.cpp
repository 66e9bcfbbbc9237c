// Bad input gets a clear std::invalid_argument naming the argument, never a crash or garbage.
#include <catch2/catch.hpp>

#include <kinoplan/kinoplan.hpp>

using namespace kinoplan;
using Catch::Matchers::Contains;

namespace {
ActionTrajectory<2> one_second() {
  ActionTrajectory<2> a;
  a.append(Eigen::Vector2d(0.5, 0.1), 1.0);
  return a;
}
}  // namespace

TEST_CASE("simulate rejects bad arguments by name", "[errors]") {
  systems::Unicycle unicycle;
  const Eigen::Vector3d x0(0, 0, 0);
  const auto a = one_second();
  CHECK_THROWS_WITH(simulate_named(unicycle, x0, a, "rk4", -0.1), Contains("step"));
  CHECK_THROWS_WITH(simulate_named(unicycle, x0, a, "rk4", 0.0), Contains("step"));
  CHECK_THROWS_WITH(simulate_named(unicycle, x0, a, "rk4", std::nan("")), Contains("step"));
  CHECK_THROWS_WITH(simulate_named(unicycle, Eigen::Vector3d(0, std::nan(""), 0), a, "rk4", 0.1),
                    Contains("x0") && Contains("finite"));
  CHECK_THROWS_WITH(simulate_named(unicycle, Eigen::Vector3d(0, INFINITY, 0), a, "rk4", 0.1), Contains("x0"));
  CHECK_THROWS_WITH(simulate_named(unicycle, x0, a, "midpoint", 0.1),
                    Contains("integrator") && Contains("midpoint"));
  CHECK_THROWS_WITH(simulate_named(unicycle, x0, a, "exact", 0.1), Contains("linear"));
  CHECK_THROWS_WITH(simulate_named(unicycle, x0, a, "rk45", 0.1, false, -1.0), Contains("rtol"));
  CHECK_THROWS_WITH(simulate_named(unicycle, x0, a, "cvode", 0.1, false, 1e-6, 0.0), Contains("atol"));
  ActionTrajectory<2> too_fast;
  too_fast.append(Eigen::Vector2d(5.0, 0.0), 1.0);
  CHECK_THROWS_WITH(simulate_named(unicycle, x0, too_fast, "rk4", 0.1), Contains("controls[0].u"));
  CHECK_THROWS_AS(simulate_named(unicycle, x0, too_fast, "rk4", 0.1), std::invalid_argument);
}

TEST_CASE("dynamic-size input of the wrong dimension is refused", "[errors]") {
  systems::IntegratorChain<> chain(2, 2);
  ActionTrajectory<Eigen::Dynamic> a;
  a.append(Eigen::Vector2d(0.1, 0.1), 1.0);
  CHECK_THROWS_WITH(simulate_named(chain, Eigen::VectorXd::Zero(3), a, "rk4", 0.1),
                    Contains("x0") && Contains("dimension 3") && Contains("expected 4"));
  ActionTrajectory<Eigen::Dynamic> wrong;
  wrong.append(Eigen::Vector3d(0.1, 0.1, 0.1), 1.0);
  CHECK_THROWS_WITH(simulate_named(chain, Eigen::VectorXd::Zero(4), wrong, "rk4", 0.1),
                    Contains("controls[0].u"));
}

TEST_CASE("action trajectories refuse non-positive durations and NaN actions", "[errors]") {
  ActionTrajectory<2> a;
  CHECK_THROWS_WITH(a.append(Eigen::Vector2d(0, 0), 0.0), Contains("duration"));
  CHECK_THROWS_WITH(a.append(Eigen::Vector2d(0, 0), -1.0), Contains("duration"));
  CHECK_THROWS_WITH(a.append(Eigen::Vector2d(0, 0), INFINITY), Contains("duration"));
  CHECK_THROWS_WITH(a.append(Eigen::Vector2d(std::nan(""), 0), 1.0), Contains("action"));
  CHECK(a.empty());
}

TEST_CASE("system parameters are validated at construction", "[errors]") {
  using systems::Pendulum;
  CHECK_THROWS_WITH(Pendulum({-1.0, 1.0, 9.81, 0.0}), Contains("length"));
  CHECK_THROWS_WITH(Pendulum({1.0, 0.0, 9.81, 0.0}), Contains("mass"));
  CHECK_THROWS_WITH(Pendulum({1.0, 1.0, -9.81, 0.0}), Contains("gravity"));
  CHECK_THROWS_WITH(Pendulum({1.0, 1.0, 9.81, -0.1}), Contains("drag"));
  CHECK_THROWS_WITH(systems::Unicycle({0.0, 1.0}), Contains("max_speed"));
  CHECK_THROWS_WITH(systems::IntegratorChain<>(0, 1), Contains("order"));
  CHECK_THROWS_WITH(systems::IntegratorChain<>(2, 0), Contains("dim"));
  CHECK_THROWS_WITH((systems::IntegratorChain<2, 1>(3, 1)), Contains("order"));
  CHECK_THROWS_WITH((Topology(2).set_real(0, 1.0, 0.0)), Contains("lower <= upper"));
  CHECK_THROWS_AS(Topology(2).set_angle(2), kinoplan::invalid_argument);
}

TEST_CASE("action sets refuse restricted values outside their bounds", "[errors]") {
  ActionSet<2> set(Eigen::Vector2d(-1.0, -0.5), Eigen::Vector2d(1.0, 0.5));
  CHECK_THROWS_WITH(set.restrict_values(2, {0.0}), Contains("coordinate 2"));
  CHECK_THROWS_WITH(set.restrict_values(0, {}), Contains("empty"));
  CHECK_THROWS_WITH(set.restrict_values(0, {0.0, 1.5}), Contains("1.5") && Contains("outside"));
  set.restrict_values(0, {-1.0, 1.0});
  CHECK(set.values(0) == std::vector<double>{-1.0, 1.0});
  CHECK(set.values(1).empty());
  CHECK(set.contains(Eigen::Vector2d(1.0, 0.3)));
  CHECK_FALSE(set.contains(Eigen::Vector2d(0.0, 0.3)));  // 0 is not an allowed value
}
