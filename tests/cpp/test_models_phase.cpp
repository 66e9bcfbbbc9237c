// The models of Sections 13.1.3 and 13.2 against mathematics: closed-form motions (helix, circle,
// arcs, rolling along a latitude), the Lie-bracket motion of the nonholonomic integrator, linear
// systems against the matrix exponential and a harmonic oscillator, the integrator combinator of
// Section 13.2.4 against the book's named models, and analytic Jacobians against finite
// differences.
#include <catch2/catch.hpp>

#include <kinoplan/kinoplan.hpp>
#include <kinoplan/systems/phase_space.hpp>
#include <kinoplan/systems/velocity_constraints.hpp>
#include <kinoplan/systems/wheeled.hpp>

#include <random>
#include "model_test_support.hpp"

using namespace kinoplan;
using namespace kinoplan::systems;
using Catch::Contains;

using model_test::constant;
using model_test::rk4;
using model_test::tight;

namespace {


template <class S>
TrajectoryOf<S> rk45(const S& sys, const typename S::State& x0, const ActionTrajectoryOf<S>& a, double step = 0.05) {
  return simulate_named(sys, x0, a, "rk45", step, false, 1e-11, 1e-13);
}

std::mt19937& rng() {
  static std::mt19937 engine(20261213);
  return engine;
}

double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng()); }

// A random point of the box [lo, hi]^n (dimension taken from the vector).
template <class V>
V random_vector(Eigen::Index n, double lo, double hi) {
  V v = zero_vector<V>(n);
  for (Eigen::Index i = 0; i < n; ++i) v(i) = uniform(lo, hi);
  return v;
}

// Closed-form Jacobians against central differences at `points` random (x, u).
template <class S>
void check_jacobians(const S& sys, double state_range, double action_range, int points = 20) {
  static_assert(AnalyticJacobians<S>);
  for (int k = 0; k < points; ++k) {
    const auto x = random_vector<typename S::State>(sys.state_dim(), -state_range, state_range);
    const auto u = random_vector<typename S::Action>(sys.action_dim(), -action_range, action_range);
    const auto fd = finite_difference_jacobians(sys, x, u);
    const auto jx = sys.jacobian_x(x, u);
    const auto ju = sys.jacobian_u(x, u);
    INFO("x = " << x.transpose() << ", u = " << u.transpose());
    CHECK((jx - fd.A).cwiseAbs().maxCoeff() < 1e-7 * (1.0 + jx.cwiseAbs().maxCoeff()));
    CHECK((ju - fd.B).cwiseAbs().maxCoeff() < 1e-7 * (1.0 + ju.cwiseAbs().maxCoeff()));
  }
}

// f of two systems agree at random points; `to_b` maps an action of `a` to one of `b`.
template <class A, class B, class Map>
void check_same_f(const A& a, const B& b, Map to_b, double state_range = 1.2, int points = 200) {
  for (int k = 0; k < points; ++k) {
    const auto x = random_vector<typename A::State>(a.state_dim(), -state_range, state_range);
    const auto u = random_vector<typename A::Action>(a.action_dim(), -1.0, 1.0);
    const typename B::State xb = x;
    const Eigen::VectorXd fa = a.f(x, u), fb = b.f(xb, to_b(u));
    INFO("x = " << x.transpose() << ", u = " << u.transpose());
    REQUIRE(fa.size() == fb.size());
    CHECK((fa - fb).cwiseAbs().maxCoeff() <= 1e-14 * (1.0 + fa.cwiseAbs().maxCoeff()));
  }
}

// The state spaces agree coordinate by coordinate (kind and bounds).
void check_same_topology(const Topology& a, const Topology& b) {
  REQUIRE(a.dim() == b.dim());
  for (int i = 0; i < a.dim(); ++i) {
    INFO("coordinate " << i);
    CHECK(a.kind(i) == b.kind(i));
    CHECK(a.lower(i) == b.lower(i));
    CHECK(a.upper(i) == b.upper(i));
  }
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Section 13.1.3
// ---------------------------------------------------------------------------------------------

TEST_CASE("airplane (13.20) flies a helix: circle of radius V / u_omega and linear climb", "[h1][airplane]") {
  const Airplane plane({1.5, 0.8, 0.9});
  const double uz = 0.3, w = 0.5, T = 6.0, theta0 = 0.4, V = 1.5;
  const Eigen::Vector4d x0(1.0, 2.0, 3.0, theta0);
  const auto traj = rk45(plane, x0, constant<2>(Eigen::Vector2d(uz, w), T));
  // Closed form: theta = theta0 + w t, (x, y) on the circle of radius V / w about the centre
  // (x0 - (V/w) sin theta0, y0 + (V/w) cos theta0), z = z0 + u_z t.
  const Eigen::Vector2d centre(1.0 - V / w * std::sin(theta0), 2.0 + V / w * std::cos(theta0));
  for (std::size_t k = 0; k < traj.size(); ++k) {
    const double t = traj.times()[k];
    const Eigen::Vector4d& x = traj.states()[k];
    const double theta = theta0 + w * t;
    CHECK((x.head<2>() - centre).norm() == Approx(V / w).epsilon(1e-9));
    CHECK(x(0) == Approx(centre(0) + V / w * std::sin(theta)).margin(1e-8));
    CHECK(x(1) == Approx(centre(1) - V / w * std::cos(theta)).margin(1e-8));
    CHECK(x(2) == Approx(3.0 + uz * t).margin(1e-10));
    CHECK(std::abs(wrap_angle(x(3) - theta)) < 1e-10);
  }
  CHECK(plane.state_names() == std::vector<std::string>{"x", "y", "z", "theta"});
  CHECK(plane.action_names() == std::vector<std::string>{"u_z", "u_omega"});
  CHECK(plane.topology().is_angle(3));
  CHECK(plane.action_set().upper() == Eigen::Vector2d(0.8, 0.9));
  CHECK_THROWS_WITH(Airplane({0.0, 1.0, 1.0}), Contains("speed"));
  CHECK_THROWS_WITH(Airplane({1.0, -1.0, 1.0}), Contains("max_climb_rate"));
  CHECK_THROWS_WITH(Airplane({1.0, 1.0, std::nan("")}), Contains("max_yaw_rate"));
}

TEST_CASE("circle-trapped motion (13.22) stays on its circle and turns by -u t", "[h1][circle]") {
  const CircleTrapped sys({2.0});
  const Eigen::Vector2d x0(1.2, -0.5);  // r = 1.3
  for (const double u : {0.7, -1.6}) {
    const double T = 5.0;
    const auto traj = rk45(sys, x0, constant<1>(Eigen::Matrix<double, 1, 1>(u), T));
    for (std::size_t k = 0; k < traj.size(); ++k) {
      const double t = traj.times()[k];
      const Eigen::Vector2d& x = traj.states()[k];
      // h(x, y) = x^2 + y^2 - r^2 = 0 (13.23) along the whole trajectory.
      CHECK(x.squaredNorm() == Approx(1.69).epsilon(1e-10));
      // Rotation by -u t: (x, y) = (x0 cos ut + y0 sin ut, -x0 sin ut + y0 cos ut).
      const Eigen::Vector2d exact(x0(0) * std::cos(u * t) + x0(1) * std::sin(u * t),
                                  -x0(0) * std::sin(u * t) + x0(1) * std::cos(u * t));
      CHECK((x - exact).norm() < 1e-9);
    }
  }
  // The velocity satisfies the Pfaffian constraint 2 x x' + 2 y y' = 0 (13.25) everywhere.
  for (int k = 0; k < 50; ++k) {
    const Eigen::Vector2d x = random_vector<Eigen::Vector2d>(2, -3, 3);
    const Eigen::Matrix<double, 1, 1> u(uniform(-2, 2));
    CHECK(std::abs(x.dot(sys.f(x, u))) < 1e-14);
  }
  CHECK_THROWS_WITH(CircleTrapped({0.0}), Contains("max_rate"));
}

TEST_CASE("box pusher turns on arcs of radius L / tan b left and L / tan |a| right, never reverses",
          "[h1][box]") {
  const double a = -0.3, b = 0.6, L = 1.5;
  const BoxPusher box({a, b, L, 1.0});
  CHECK(box.min_left_radius() == Approx(L / std::tan(b)));
  CHECK(box.min_right_radius() == Approx(L / std::tan(0.3)));
  const Eigen::Vector3d x0(0.0, 0.0, 0.0);
  for (const double steer : {b, a}) {
    // From the origin heading along +x, a turn of curvature kappa = tan(steer) / L has its centre
    // at (0, 1 / kappa): left of the robot for steer > 0, right for steer < 0.
    const double radius = L / std::tan(std::abs(steer));
    const Eigen::Vector2d centre(0.0, steer > 0 ? radius : -radius);
    const auto traj = rk45(box, x0, constant<2>(Eigen::Vector2d(1.0, steer), 4.0));
    for (const auto& x : traj.states()) CHECK((x.head<2>() - centre).norm() == Approx(radius).epsilon(1e-9));
    const double heading = std::tan(steer) / L * 4.0;
    CHECK(std::abs(wrap_angle(traj.final_state()(2) - heading)) < 1e-10);
  }
  // U = [0, max_speed] x [a, b]: reverse speeds and steering outside [a, b] are not actions.
  CHECK_FALSE(box.action_set().contains(Eigen::Vector2d(-0.5, 0.0)));
  CHECK_FALSE(box.action_set().contains(Eigen::Vector2d(0.5, b + 0.01)));
  CHECK_FALSE(box.action_set().contains(Eigen::Vector2d(0.5, a - 0.01)));
  CHECK(box.action_set().contains(Eigen::Vector2d(0.0, a)));
  CHECK_THROWS_WITH(simulate_named(box, x0, constant<2>(Eigen::Vector2d(-0.5, 0.0), 1.0), "rk4", 0.1),
                    Contains("outside the action set"));
  CHECK_THROWS_WITH(BoxPusher({0.1, 0.5}), Contains("a must lie"));
  CHECK_THROWS_WITH(BoxPusher({-1.6, 0.5}), Contains("a must lie"));
  CHECK_THROWS_WITH(BoxPusher({-0.5, 0.0}), Contains("b must lie"));
  CHECK_THROWS_WITH(BoxPusher({-0.5, pi / 2}), Contains("b must lie"));
  CHECK_THROWS_WITH(BoxPusher({-0.5, 0.5, 0.0}), Contains("wheelbase"));
  CHECK_THROWS_WITH(BoxPusher({-0.5, 0.5, 1.0, -1.0}), Contains("max_speed"));
}

TEST_CASE("plate-ball (13.21) rolls without slipping and follows the geodesic curvature", "[h1][ball]") {
  const double rho = 0.7;
  const PlateBall ball({rho, 2.0});
  using State = PlateBall::State;
  SECTION("no slip: the contact point moves in the plane at rho times the rolling rate") {
    for (int k = 0; k < 100; ++k) {
      State x = random_vector<State>(5, -3, 3);
      x(0) = uniform(-1.4, 1.4);
      const Eigen::Vector2d u = random_vector<Eigen::Vector2d>(2, -2, 2);
      const State v = ball.f(x, u);
      CHECK(v(2) * v(2) + v(3) * v(3) == Approx(rho * rho * u.squaredNorm()).epsilon(1e-13));
      // The contact point moves on the ball at the same speed: theta' and cos(theta) phi' are
      // the components of its velocity along the meridian and the latitude circle (unit sphere).
      const double on_sphere = v(0) * v(0) + std::pow(std::cos(x(0)) * v(1), 2);
      CHECK(on_sphere == Approx(u.squaredNorm()).epsilon(1e-13));
    }
  }
  SECTION("rolling along a meridian (u1 = 0): a straight line of length rho |u2| t") {
    State x0;
    x0 << 0.2, 0.5, 1.0, -1.0, 0.8;
    const double u2 = 0.6, T = 3.0;
    const auto traj = rk45(ball, x0, constant<2>(Eigen::Vector2d(0.0, u2), T));
    for (std::size_t k = 0; k < traj.size(); ++k) {
      const double t = traj.times()[k];
      const State& x = traj.states()[k];
      CHECK(x(0) == Approx(0.2 - u2 * t).margin(1e-10));
      CHECK(x(1) == Approx(0.5).margin(1e-12));
      CHECK(x(4) == Approx(0.8).margin(1e-12));
      CHECK(x(2) == Approx(1.0 - rho * u2 * std::cos(0.8) * t).margin(1e-10));
      CHECK(x(3) == Approx(-1.0 + rho * u2 * std::sin(0.8) * t).margin(1e-10));
    }
  }
  SECTION("rolling along the latitude theta0 (u2 = 0): a plane circle of radius rho / tan theta0") {
    // A no-slip no-spin rolling maps a curve on the sphere to a plane curve of equal geodesic
    // curvature; the latitude circle at theta0 has geodesic curvature tan(theta0) / rho.
    const double theta0 = 0.5, u1 = 0.8, T = 4.0, psi0 = 0.3;
    State x0;
    x0 << theta0, 0.1, 0.4, 0.2, psi0;
    const auto traj = rk45(ball, x0, constant<2>(Eigen::Vector2d(u1, 0.0), T));
    const double c = u1 * std::tan(theta0), radius = rho / std::tan(theta0);
    // psi = psi0 - c t, x = x0 - (u1 rho / c)(cos psi - cos psi0), y = y0 + (u1 rho / c)(sin psi - sin psi0).
    const Eigen::Vector2d centre(0.4 + radius * std::cos(psi0), 0.2 - radius * std::sin(psi0));
    for (std::size_t k = 0; k < traj.size(); ++k) {
      const double t = traj.times()[k];
      const State& x = traj.states()[k];
      const double psi = psi0 - c * t;
      CHECK(x(0) == Approx(theta0).margin(1e-12));
      CHECK(std::abs(wrap_angle(x(1) - (0.1 + u1 / std::cos(theta0) * t))) < 1e-9);
      CHECK(std::abs(wrap_angle(x(4) - psi)) < 1e-9);
      CHECK((x.segment<2>(2) - centre).norm() == Approx(radius).epsilon(1e-9));
      CHECK(x(2) == Approx(0.4 - radius * (std::cos(psi) - std::cos(psi0))).margin(1e-9));
      CHECK(x(3) == Approx(0.2 + radius * (std::sin(psi) - std::sin(psi0))).margin(1e-9));
    }
  }
  CHECK(ball.state_names() == std::vector<std::string>{"theta", "phi", "x", "y", "psi"});
  CHECK_FALSE(ball.topology().is_angle(0));
  CHECK(ball.topology().is_angle(1));
  CHECK(ball.topology().is_angle(4));
  CHECK_THROWS_WITH(PlateBall({-1.0}), Contains("radius"));
  CHECK_THROWS_WITH(PlateBall({1.0, 0.0}), Contains("max_rate"));
}

// ---------------------------------------------------------------------------------------------
// Section 13.2: linear systems and the nonholonomic integrator
// ---------------------------------------------------------------------------------------------

static_assert(LinearSystem<LinearModel<>>);
static_assert(LinearSystem<LinearModel<3, 2>>);
static_assert(AnalyticJacobians<LinearModel<Eigen::Dynamic, Eigen::Dynamic, 8>>);
static_assert(LinearModel<Eigen::Dynamic, Eigen::Dynamic, 8>::State::MaxRowsAtCompileTime == 8);

namespace {
// Example 13.5 (13.38).
Eigen::MatrixXd example_a() {
  return (Eigen::MatrixXd(3, 3) << 0, std::sqrt(2.0), 1, 1, -1, 4, 2, 0, 1).finished();
}
Eigen::MatrixXd example_b() { return (Eigen::MatrixXd(3, 2) << 1, 0, 0, 1, 1, 1).finished(); }
}  // namespace

TEST_CASE("linear system (13.37): RK45 agrees with the matrix exponential on Example 13.5", "[h1][linear]") {
  ActionTrajectory<2> a2;
  a2.append(Eigen::Vector2d(0.5, -1.0), 0.6);
  a2.append(Eigen::Vector2d(-1.0, 0.3), 0.8);
  const Eigen::Vector3d x0(0.1, -0.2, 0.3);
  auto compare = [&](const auto& sys) {
    using S = std::remove_cvref_t<decltype(sys)>;
    ActionTrajectoryOf<S> a;
    for (const auto& s : a2.segments()) a.append(typename S::Action(s.action), s.duration);
    const typename S::State x = x0;
    const auto exact = simulate_named(sys, x, a, "exact", 0.05).final_state();
    const auto numeric = simulate_named(sys, x, a, "rk45", 0.05, false, 1e-12, 1e-14).final_state();
    // The system is unstable (eigenvalues up to ~3.4); the states reach O(10).
    CHECK((exact - numeric).norm() < 1e-9 * exact.norm());
    CHECK(sys.jacobian_x(x, a.segments()[0].action) == sys.A());
    CHECK(sys.jacobian_u(x, a.segments()[0].action) == sys.B());
    check_jacobians(sys, 2.0, 1.0, 3);
  };
  compare(LinearModel<3, 2>(example_a(), example_b()));
  compare(LinearModel<>(example_a(), example_b()));
  compare(LinearModel<Eigen::Dynamic, Eigen::Dynamic, 8>(example_a(), example_b()));
  const LinearModel<> sys(example_a(), example_b(), 2.0);
  CHECK(sys.state_names() == std::vector<std::string>{"x1", "x2", "x3"});
  CHECK(sys.action_names() == std::vector<std::string>{"u1", "u2"});
  CHECK(sys.action_set().upper() == Eigen::Vector2d(2.0, 2.0));
}

TEST_CASE("linear system: the exact integrator reproduces the forced harmonic oscillator", "[h1][linear]") {
  // x'' = -w^2 x + u: x(t) = u / w^2 + (x0 - u / w^2) cos wt + (v0 / w) sin wt.
  const double w = 1.7, u = 0.4, T = 3.3;
  const LinearModel<2, 1> osc((Eigen::MatrixXd(2, 2) << 0, 1, -w * w, 0).finished(),
                              (Eigen::MatrixXd(2, 1) << 0, 1).finished());
  const Eigen::Vector2d x0(0.5, -0.3);
  const auto traj = simulate_named(osc, x0, constant<1>(Eigen::Matrix<double, 1, 1>(u), T), "exact", 0.1);
  for (std::size_t k = 0; k < traj.size(); ++k) {
    const double t = traj.times()[k], xe = u / (w * w);
    const Eigen::Vector2d exact(xe + (x0(0) - xe) * std::cos(w * t) + x0(1) / w * std::sin(w * t),
                                -(x0(0) - xe) * w * std::sin(w * t) + x0(1) * std::cos(w * t));
    CHECK((traj.states()[k] - exact).norm() < 1e-12);
  }
}

TEST_CASE("linear system: shape and value errors name the matrix", "[h1][linear][errors]") {
  const Eigen::MatrixXd a = example_a(), b = example_b();
  CHECK_THROWS_WITH(LinearModel<>(Eigen::MatrixXd::Zero(3, 2), b), Contains("A must be square"));
  CHECK_THROWS_WITH(LinearModel<>(a, Eigen::MatrixXd::Zero(2, 2)), Contains("B must have n = 3 rows"));
  CHECK_THROWS_WITH(LinearModel<>(a, Eigen::MatrixXd::Zero(3, 0)), Contains("at least one column"));
  CHECK_THROWS_WITH(LinearModel<>(Eigen::MatrixXd::Zero(0, 0), Eigen::MatrixXd::Zero(0, 1)),
                    Contains("at least one row"));
  Eigen::MatrixXd bad = a;
  bad(1, 2) = std::nan("");
  CHECK_THROWS_WITH(LinearModel<>(bad, b), Contains("A must be finite"));
  Eigen::MatrixXd bad_b = b;
  bad_b(0, 0) = INFINITY;
  CHECK_THROWS_WITH(LinearModel<>(a, bad_b), Contains("B must be finite"));
  CHECK_THROWS_WITH((LinearModel<2, 2>(a, b)), Contains("compile-time n = 2"));
  CHECK_THROWS_WITH((LinearModel<3, 1>(a, b)), Contains("compile-time m = 1"));
  CHECK_THROWS_WITH((LinearModel<Eigen::Dynamic, Eigen::Dynamic, 2>(a, b)), Contains("storage bound 2"));
  CHECK_THROWS_WITH(LinearModel<>(a, b, 0.0), Contains("u_max"));
  CHECK_THROWS_WITH(LinearModel<>(a, b, Eigen::VectorXd::Zero(3), Eigen::VectorXd::Ones(2)), Contains("u_lower"));
}

TEST_CASE("nonholonomic integrator (13.43): the bracket loop moves x3 by exactly 2 e^2", "[h1][brockett]") {
  // (u1, u2) = (1, 0), (0, 1), (-1, 0), (0, -1), each for time e, from (a, b, c):
  //   leg 1: x1 = a + t, x3' = -b         -> x3 = c - b e
  //   leg 2: x2 = b + t, x3' = a + e      -> x3 += (a + e) e
  //   leg 3: x1 = a + e - t, x3' = b + e  -> x3 += (b + e) e
  //   leg 4: x2 = b + e - t, x3' = -a     -> x3 -= a e
  // Sum: x3 = c + 2 e^2 and (x1, x2) = (a, b), whatever the start: the motion along the Lie
  // bracket [g1, g2] = (0, 0, 2) of the two vector fields. Reversed order: c - 2 e^2. x3' is
  // constant on every leg, so RK4 is exact up to rounding.
  const NonholonomicIntegrator sys;
  for (int trial = 0; trial < 5; ++trial) {
    const Eigen::Vector3d x0 = random_vector<Eigen::Vector3d>(3, -2, 2);
    const double e = uniform(0.1, 1.0);
    for (const double orientation : {1.0, -1.0}) {
      ActionTrajectory<2> loop;
      const std::vector<Eigen::Vector2d> legs = {{1, 0}, {0, 1}, {-1, 0}, {0, -1}};
      for (const auto& leg : legs)
        loop.append(orientation > 0 ? leg : Eigen::Vector2d(leg(1), leg(0)), e);
      RK4 rk4;
      const Eigen::Vector3d x = simulate(sys, x0, loop, rk4, 0.1).final_state();
      CHECK(x(0) == Approx(x0(0)).margin(1e-13));
      CHECK(x(1) == Approx(x0(1)).margin(1e-13));
      CHECK(x(2) - x0(2) == Approx(orientation * 2 * e * e).margin(1e-13));
    }
  }
  // Driftless (13.42): u = 0 gives zero velocity.
  CHECK(sys.f(Eigen::Vector3d(1, 2, 3), Eigen::Vector2d::Zero()) == Eigen::Vector3d::Zero());
  CHECK_THROWS_WITH(NonholonomicIntegrator({-1.0}), Contains("max_rate"));
}

TEST_CASE("closed-form Jacobians of the Section 13.1.3 and 13.2 models equal finite differences",
          "[h1][jacobians]") {
  check_jacobians(BoxPusher({-0.4, 0.7, 1.3, 1.0}), 3.0, 0.7);
  check_jacobians(Airplane({1.3, 1.0, 1.0}), 3.0, 1.0);
  check_jacobians(PlateBall({0.8, 1.0}), 1.2, 1.0);  // |theta| < 1.2 stays inside the chart
  check_jacobians(CircleTrapped(), 3.0, 1.0);
  check_jacobians(NonholonomicIntegrator(), 3.0, 1.0);
}

// ---------------------------------------------------------------------------------------------
// Section 13.2.4: placing integrators in front of action variables
// ---------------------------------------------------------------------------------------------

static_assert(AddIntegrators<Unicycle, 1>::State::RowsAtCompileTime == 4);
static_assert(AddIntegrators<Unicycle>::State::RowsAtCompileTime == Eigen::Dynamic);
static_assert(AddIntegrators<Unicycle>::State::MaxRowsAtCompileTime == 5);  // bounded, no heap
static_assert(AnalyticJacobians<AddIntegrators<SimpleCar, 1>>);
static_assert(!AnalyticJacobians<AddIntegrators<Unicycle, 1>>);
static_assert(LinearSystem<LinearModel<2, 1>> && System<AddIntegrators<LinearModel<2, 1>, 1>>);

TEST_CASE("combinator on the unicycle gives the better (13.45) and second-order (13.46) unicycles",
          "[h1][combinator]") {
  const auto same = [](const auto& u) { return u; };
  SECTION("13.45") {
    const BetterUnicycle named({1.5, 0.7, 0.9});
    const AddIntegrators<Unicycle, 1> built(Unicycle({1.5, 0.9}), {{0, 0.7}});
    check_same_f(named, built, same);
    check_same_topology(named.topology(), built.topology());
    CHECK(named.action_set().lower() == built.action_set().lower());
    CHECK(named.action_set().upper() == built.action_set().upper());
    CHECK(built.state_names() == named.state_names());
    CHECK(built.action_names() == named.action_names());
    // The run-time-K version is the same system with bounded storage.
    const AddIntegrators<Unicycle> dynamic(Unicycle({1.5, 0.9}), {{0, 0.7}});
    check_same_f(named, dynamic, same);
    CHECK(dynamic.state_dim() == 4);
  }
  SECTION("13.46") {
    const SecondOrderUnicycle named({1.5, 0.9, 0.7, 0.4});
    const AddIntegrators<Unicycle, 2> built(Unicycle({1.5, 0.9}), {{0, 0.7}, {1, 0.4}});
    check_same_f(named, built, same);
    check_same_topology(named.topology(), built.topology());
    CHECK(named.action_set().upper() == built.action_set().upper());
    CHECK(built.state_names() == named.state_names());
    CHECK(built.action_names() == named.action_names());
    // Chaining one integrator at a time gives the same system.
    const AddIntegrators<AddIntegrators<Unicycle, 1>, 1> chained(
        AddIntegrators<Unicycle, 1>(Unicycle({1.5, 0.9}), {{0, 0.7}}), {{1, 0.4}});
    check_same_f(named, chained, same);
    CHECK(chained.state_names() == named.state_names());
  }
}

TEST_CASE("combinator on the simple car gives the continuous (13.47) and C1 (13.48) steering cars",
          "[h1][combinator]") {
  const double L = 1.4, steer = 0.55;
  const SimpleCar car({L, steer, CarSpeeds::continuous, 1.0});
  // (13.47) and (13.48) fix s = 1: the combinator's u_s is set to 1.
  const auto unit_speed = [](const Eigen::Matrix<double, 1, 1>& u) { return Eigen::Vector2d(1.0, u(0)); };
  const ContinuousSteeringCar continuous({L, steer, 0.8});
  const AddIntegrators<SimpleCar, 1> steered(car, {{1, 0.8}});
  check_same_f(continuous, steered, unit_speed, 1.0);
  check_same_topology(continuous.topology(), steered.topology());
  CHECK(steered.state_names() == continuous.state_names());
  CHECK(steered.action_names() == std::vector<std::string>{"u_s", "u_omega"});
  CHECK(steered.action_set().upper()(1) == continuous.action_set().upper()(0));

  const SmoothSteeringCar smooth({L, steer, 0.8, 0.3});
  const AddIntegrators<AddIntegrators<SimpleCar, 1>, 1> smoothed(steered, {{1, 0.3}});
  check_same_f(smooth, smoothed, unit_speed, 0.8);
  check_same_topology(smooth.topology(), smoothed.topology());
  CHECK(smoothed.state_names() == smooth.state_names());
  CHECK(smoothed.action_names() == std::vector<std::string>{"u_s", "u_alpha"});
  CHECK(smoothed.action_set().upper()(1) == smooth.action_set().upper()(0));
  // The combinator's closed-form Jacobians (built from SimpleCar's) against finite differences.
  check_jacobians(steered, 0.5, 0.5);
  check_jacobians(smoothed, 0.5, 0.5);
}

TEST_CASE("the second-order car is the simple car (13.15) with integrators on speed and steering",
          "[h1][combinator]") {
  const double L = 1.3, steer = 0.5, speed = 2.0, accel = 0.7, rate = 0.9;
  const SecondOrderCar named({L, steer, speed, accel, rate});
  const AddIntegrators<SimpleCar, 2> built(SimpleCar({L, steer, CarSpeeds::continuous, speed}), {{0, accel}, {1, rate}});
  check_same_f(named, built, [](const auto& u) { return u; }, 1.0);
  check_same_topology(named.topology(), built.topology());
  CHECK(named.action_set().lower() == built.action_set().lower());
  CHECK(named.action_set().upper() == built.action_set().upper());
  CHECK(built.state_names() == named.state_names());
  CHECK(built.action_names() == named.action_names());
  CHECK_THROWS_WITH(SecondOrderCar({1.0, 1.6, 1.0, 1.0, 1.0}), Contains("max_steer"));
  CHECK_THROWS_WITH(SecondOrderCar({1.0, 0.5, 1.0, -1.0, 1.0}), Contains("max_acceleration"));
}

TEST_CASE("combinator on the differential drive gives the smooth differential drive (13.49)",
          "[h1][combinator]") {
  const SmoothDifferentialDrive named({0.3, 0.8, 2.0, 1.5});
  const AddIntegrators<DifferentialDrive, 2> built(DifferentialDrive({0.3, 0.8, DriveForm::wheels, 2.0}),
                                                   {{0, 1.5}, {1, 1.5}});
  check_same_f(named, built, [](const auto& u) { return u; }, 2.0);
  check_same_topology(named.topology(), built.topology());
  CHECK(named.action_set().upper() == built.action_set().upper());
  CHECK(built.state_names() == named.state_names());
  CHECK(built.action_names() == named.action_names());
  check_jacobians(built, 2.0, 1.5);
}

TEST_CASE("an integrator makes the speed continuous: s = s0 + u_a t, distance s0 t + u_a t^2 / 2",
          "[h1][combinator]") {
  const BetterUnicycle sys;
  const double s0 = 0.2, ua = 0.5, theta = 0.7, T = 1.5;
  const Eigen::Vector4d x0(1.0, -1.0, theta, s0);
  RK4 rk4;
  const auto traj = simulate(sys, x0, constant<2>(Eigen::Vector2d(ua, 0.0), T), rk4, 0.01);
  for (std::size_t k = 0; k < traj.size(); ++k) {
    const double t = traj.times()[k], d = s0 * t + ua * t * t / 2;
    const Eigen::Vector4d exact(1.0 + d * std::cos(theta), -1.0 + d * std::sin(theta), theta, s0 + ua * t);
    CHECK((traj.states()[k] - exact).norm() < 1e-12);  // quadratic in t: RK4 is exact
  }
  // SmoothSteeringCar: constant u_alpha makes phi quadratic in time.
  const SmoothSteeringCar car;
  Eigen::Matrix<double, 5, 1> z0;
  z0 << 0, 0, 0, -0.1, 0.2;
  const auto steer = simulate(car, z0, constant<1>(Eigen::Matrix<double, 1, 1>(0.3), 1.0), rk4, 0.01);
  CHECK(steer.final_state()(3) == Approx(-0.1 + 0.2 + 0.3 / 2).margin(1e-13));
  CHECK(steer.final_state()(4) == Approx(0.2 + 0.3).margin(1e-13));
}

TEST_CASE("combinator: bounds, kept restrictions, kappa and errors", "[h1][combinator][errors]") {
  const SimpleCar reeds_shepp({1.0, 0.5, CarSpeeds::reeds_shepp, 2.0});
  // Integrating the steering keeps the speed restriction u_s in {-2, 0, 2}...
  const AddIntegrators<SimpleCar, 1> steered(reeds_shepp, {{1, 0.25}});
  CHECK(steered.action_set().values(0) == std::vector<double>{-2.0, 0.0, 2.0});
  CHECK(steered.action_set().lower() == Eigen::Vector2d(-2.0, -0.25));
  CHECK(steered.topology().lower(3) == -0.5);
  CHECK(steered.topology().upper(3) == 0.5);
  CHECK(steered.topology().is_angle(2));
  CHECK(steered.action_set().discrete().empty());
  // ...integrating the speed turns the gears into the interval [-2, 2] of the state s.
  const AddIntegrators<SimpleCar, 1> accelerated(reeds_shepp, {{0, 3.0}});
  CHECK(accelerated.action_set().values(0).empty());
  CHECK(accelerated.topology().lower(3) == -2.0);
  CHECK(accelerated.topology().upper(3) == 2.0);
  CHECK(accelerated.state_names() == std::vector<std::string>{"x", "y", "theta", "s"});
  CHECK(accelerated.action_names() == std::vector<std::string>{"u_a", "u_phi"});
  // kappa forgets the integrated actions.
  const Eigen::Vector4d z(1, 2, 3, 4);
  CHECK(accelerated.configuration(z) == Eigen::Vector3d(1, 2, 3));
  // Names given explicitly win; an unknown action name gets the "_dot" default.
  const AddIntegrators<Pendulum> thrust(Pendulum(), {{0, 5.0, "", ""}});
  CHECK(thrust.state_names() == std::vector<std::string>{"theta", "theta_dot", "f"});
  CHECK(thrust.action_names() == std::vector<std::string>{"u_f_dot"});
  const AddIntegrators<Pendulum> named(Pendulum(), {{0, 5.0, "force", "u_jerk"}});
  CHECK(named.state_names().back() == "force");
  CHECK(named.action_names() == std::vector<std::string>{"u_jerk"});

  CHECK_THROWS_WITH((AddIntegrators<Unicycle>(Unicycle(), {})), Contains("at least one"));
  CHECK_THROWS_WITH((AddIntegrators<Unicycle>(Unicycle(), {{2}})), Contains("integrators[0].action must lie in [0, 2)"));
  CHECK_THROWS_WITH((AddIntegrators<Unicycle>(Unicycle(), {{0}, {0}})), Contains("integrated twice"));
  CHECK_THROWS_WITH((AddIntegrators<Unicycle>(Unicycle(), {{1, -1.0}})), Contains("integrators[0].max_rate"));
  CHECK_THROWS_WITH((AddIntegrators<Unicycle, 2>(Unicycle(), {{1}})), Contains("compile-time K = 2"));
}

TEST_CASE("combinator on a run-time-sized system (car with trailers) keeps bounded storage",
          "[h1][combinator]") {
  using Built = AddIntegrators<TrailerCar, 1>;
  static_assert(Built::State::RowsAtCompileTime == Eigen::Dynamic);
  static_assert(Built::State::MaxRowsAtCompileTime == 3 + TrailerCar::max_trailers + 1);
  const TrailerCar car({1.0, 0.6, 1.0, {1.0, 0.5}});
  const Built built(car, {{0, 2.0}});
  REQUIRE(built.state_dim() == 6);
  for (int k = 0; k < 20; ++k) {
    const Built::State z = random_vector<Built::State>(6, -1.0, 1.0);
    const Eigen::Vector2d u = random_vector<Eigen::Vector2d>(2, -0.5, 0.5);
    // The integrated speed z_5 drives the car: f = (f_car(x, (z_5, u_phi)), u_a).
    const TrailerCar::State x = z.head(5);
    const TrailerCar::State expected = car.f(x, Eigen::Vector2d(z(5), u(1)));
    const Built::State got = built.f(z, u);
    CHECK((got.head(5) - expected).norm() == 0.0);
    CHECK(got(5) == u(0));
  }
  CHECK(built.state_names().back() == "s");
  CHECK(built.topology().is_angle(4));
}

TEST_CASE("named phase-space models validate their parameters", "[h1][errors]") {
  CHECK_THROWS_WITH(BetterUnicycle({0.0}), Contains("max_speed"));
  CHECK_THROWS_WITH(BetterUnicycle({1.0, -1.0}), Contains("max_acceleration"));
  CHECK_THROWS_WITH(SecondOrderUnicycle({1.0, 1.0, 1.0, 0.0}), Contains("max_angular_acceleration"));
  CHECK_THROWS_WITH(ContinuousSteeringCar({0.0}), Contains("wheelbase"));
  CHECK_THROWS_WITH(ContinuousSteeringCar({1.0, 1.6}), Contains("max_steer"));
  CHECK_THROWS_WITH(SmoothSteeringCar({1.0, 0.5, 1.0, std::nan("")}), Contains("max_steer_acceleration"));
  CHECK_THROWS_WITH(SmoothDifferentialDrive({1.0, -2.0}), Contains("axle_length"));
  CHECK_THROWS_WITH(SmoothDifferentialDrive({0.0, 1.0}), Contains("wheel_radius"));
}
