// Differential games (Section 13.5) against mathematics: closed-form motions, the capture
// condition (13.206) at its boundary, the homicidal chauffeur in the pursuer's frame, rigid-motion
// and reflection symmetries, and the adapters that turn a game into a System.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include <kinoplan/kinoplan.hpp>
#include "model_test_support.hpp"

using namespace kinoplan;
using systems::DisturbedCar;
using systems::HomicidalChauffeur;
using systems::TwoCars;

using model_test::constant;
using model_test::rk4;
using model_test::tight;

namespace {


using Scalar1 = Eigen::Matrix<double, 1, 1>;


// Pose of a car driving at speed s with constant steering phi (wheelbase L) for time t from
// (x, y, theta): a straight line when phi = 0, otherwise the circle of radius L / tan phi
// traversed at angular rate omega = s tan(phi) / L.
Eigen::Vector3d car_pose(const Eigen::Vector3d& start, double s, double phi, double wheelbase, double t) {
  const double omega = s * std::tan(phi) / wheelbase;
  const double theta = start(2) + omega * t;
  if (omega == 0.0) return {start(0) + s * t * std::cos(start(2)), start(1) + s * t * std::sin(start(2)), theta};
  const double radius = s / omega;
  return {start(0) + radius * (std::sin(theta) - std::sin(start(2))),
          start(1) - radius * (std::cos(theta) - std::cos(start(2))), theta};
}

Eigen::Matrix2d rotation(double angle) {
  Eigen::Matrix2d r;
  r << std::cos(angle), -std::sin(angle), std::sin(angle), std::cos(angle);
  return r;
}

const HomicidalChauffeur chauffeur({1.0, 0.4, 0.8, 0.6, 0.25});

}  // namespace

TEST_CASE("Homicidal chauffeur: closed-form motion of a turning pursuer and a straight evader", "[h3][games]") {
  HomicidalChauffeur::State x0;
  x0 << 0.5, -1.0, 0.3, 2.0, 1.0;
  const double u = 0.4, v = 2.2, T = 4.0;
  const WithFixedOpponent<HomicidalChauffeur> pursuer_system(chauffeur, Scalar1(v));
  RK45 rk45(1e-11, 1e-13);
  const auto final_state = advance(rk45, pursuer_system, x0, Scalar1(u), T, 0.1);
  const Eigen::Vector3d pursuer = car_pose(x0.head<3>(), 1.0, u, 0.8, T);
  CHECK((final_state.head<2>() - pursuer.head<2>()).norm() < 1e-9);
  CHECK(wrap_angle(final_state(2) - pursuer(2)) == Approx(0.0).margin(1e-9));
  CHECK((final_state.tail<2>() - (x0.tail<2>() + T * 0.4 * Eigen::Vector2d(std::cos(v), std::sin(v)))).norm() < 1e-9);
}

TEST_CASE("Homicidal chauffeur in the pursuer's frame: relative motion of straight players is linear",
          "[h3][games]") {
  // With u = 0 the pursuer's frame translates without rotating, so the evader's position in it is
  // r(t) = r(0) + t (s2 (cos(theta2 - theta1), sin(theta2 - theta1)) - (s1, 0)).
  HomicidalChauffeur::State x0;
  x0 << -1.0, 2.0, 1.1, 3.0, -0.5;
  const double v = 4.0;
  const WithFixedOpponent<HomicidalChauffeur> sys(chauffeur, Scalar1(v));
  const auto trajectory = simulate(sys, x0, constant<1>(Scalar1(0.0), 3.0), rk4, 0.1);
  const Eigen::Vector2d r0 = chauffeur.pursuer_frame(x0);
  const Eigen::Vector2d drift = 0.4 * Eigen::Vector2d(std::cos(v - 1.1), std::sin(v - 1.1)) - Eigen::Vector2d(1.0, 0.0);
  for (std::size_t k = 0; k < trajectory.size(); ++k) {
    const double t = trajectory.times()[k];
    CHECK((chauffeur.pursuer_frame(trajectory.states()[k]) - (r0 + t * drift)).norm() < 1e-12);
  }
  // Isaacs's reduced dynamics in the rotating frame: with omega = s1 tan(u) / L,
  // r' = (omega r_y - s1 + s2 cos(theta2 - theta1), -omega r_x + s2 sin(theta2 - theta1)).
  const double u = -0.35;
  const auto turning = simulate(sys, x0, constant<1>(Scalar1(u), 2.0), tight, 0.01);
  const double omega = 1.0 * std::tan(u) / 0.8;
  for (std::size_t k = 2; k + 2 < turning.size(); k += 9) {
    const double dt = 0.01;
    auto r = [&](std::size_t j) { return chauffeur.pursuer_frame(turning.states()[j]); };
    const Eigen::Vector2d rate = (r(k - 2) - 8.0 * r(k - 1) + 8.0 * r(k + 1) - r(k + 2)) / (12.0 * dt);
    const Eigen::Vector2d rk = r(k);
    const double relative_heading = v - turning.states()[k](2);
    const Eigen::Vector2d expected(omega * rk.y() - 1.0 + 0.4 * std::cos(relative_heading),
                                   -omega * rk.x() + 0.4 * std::sin(relative_heading));
    CHECK((rate - expected).norm() < 1e-7);
  }
}

TEST_CASE("Homicidal chauffeur: capture (13.206) happens exactly when the distance drops below epsilon",
          "[h3][games]") {
  // The pursuer charges along +x at speed 1, the evader flees along +x at 0.4 from 3 ahead: the
  // distance is 3 - 0.6 t and falls below epsilon = 0.25 at t* = (3 - 0.25) / 0.6.
  HomicidalChauffeur::State x0;
  x0 << 0.0, 0.0, 0.0, 3.0, 0.0;
  const WithFixedOpponent<HomicidalChauffeur> sys(chauffeur, Scalar1(0.0));
  const double t_star = (3.0 - 0.25) / 0.6;
  const auto before = advance(rk4, sys, x0, Scalar1(0.0), t_star - 1e-6, 0.01);
  const auto after = advance(rk4, sys, x0, Scalar1(0.0), t_star + 1e-6, 0.01);
  CHECK_FALSE(chauffeur.captured(before));
  CHECK(chauffeur.captured(after));
  // The strict inequality: a distance of exactly epsilon is not a capture.
  HomicidalChauffeur::State boundary;
  boundary << 1.0, 2.0, 0.7, 1.0 + 0.15, 2.0 + 0.2;  // distance 0.25 (a 3-4-5 triangle)
  CHECK_FALSE(chauffeur.captured(boundary));
  boundary(3) = 1.0 + 0.15 * (1 - 1e-9);
  CHECK(chauffeur.captured(boundary));
  // Capture depends on the positions only, never on the pursuer's heading.
  boundary(2) = -2.0;
  CHECK(chauffeur.captured(boundary));
}

TEST_CASE("Games are equivariant under rigid motions and reflections of the plane", "[h3][games]") {
  std::mt19937 rng(23);
  std::uniform_real_distribution<double> d(-2.0, 2.0), angle(-pi, pi), unit(-1.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    const double alpha = angle(rng);
    const Eigen::Matrix2d r = rotation(alpha);
    SECTION("homicidal chauffeur") {
      HomicidalChauffeur::State x;
      x << d(rng), d(rng), angle(rng), d(rng), d(rng);
      const Scalar1 u(0.6 * unit(rng));
      const double heading = pi + angle(rng);  // in [0, 2 pi]
      const HomicidalChauffeur::State xdot = chauffeur.f(x, u, Scalar1(heading));
      // Rotate the world by alpha (and translate it): velocities rotate, the turn rate stays.
      HomicidalChauffeur::State y;
      y << r * x.head<2>() + Eigen::Vector2d(0.3, -0.7), x(2) + alpha, r * x.tail<2>() + Eigen::Vector2d(0.3, -0.7);
      const HomicidalChauffeur::State ydot = chauffeur.f(y, u, Scalar1(heading + alpha));
      CHECK((ydot.head<2>() - r * xdot.head<2>()).norm() < 1e-13);
      CHECK(ydot(2) == Approx(xdot(2)).epsilon(1e-14));
      CHECK((ydot.tail<2>() - r * xdot.tail<2>()).norm() < 1e-13);
      // Mirror y -> -y: headings and steering change sign.
      HomicidalChauffeur::State m;
      m << x(0), -x(1), -x(2), x(3), -x(4);
      const HomicidalChauffeur::State mdot = chauffeur.f(m, Scalar1(-u(0)), Scalar1(2 * pi - heading));
      CHECK((mdot - (HomicidalChauffeur::State() << xdot(0), -xdot(1), -xdot(2), xdot(3), -xdot(4)).finished())
                .norm() < 1e-13);
      // The pursuer-frame coordinates are invariant under rigid motions.
      CHECK((chauffeur.pursuer_frame(y) - chauffeur.pursuer_frame(x)).norm() < 1e-12);
      CHECK(chauffeur.captured(y) == chauffeur.captured(x));
    }
    SECTION("two cars: swapping the players swaps the cars") {
      const TwoCars game({0.7, 1.3, 1.0, 2.0, 0.5, 0.3});
      const TwoCars swapped({1.3, 0.7, 2.0, 1.0, 0.3, 0.5});
      TwoCars::State x;
      x << d(rng), d(rng), angle(rng), d(rng), d(rng), angle(rng);
      const Eigen::Vector2d u(unit(rng), 0.5 * unit(rng)), v(2.0 * unit(rng), 0.3 * unit(rng));
      TwoCars::State xs;
      xs << x.tail<3>(), x.head<3>();
      const TwoCars::State xdot = game.f(x, u, v), xsdot = swapped.f(xs, v, u);
      CHECK((xsdot.head<3>() - xdot.tail<3>()).norm() < 1e-14);
      CHECK((xsdot.tail<3>() - xdot.head<3>()).norm() < 1e-14);
      // Rotating the world rotates both cars' velocities.
      TwoCars::State y = x;
      y.head<2>() = r * x.head<2>();
      y.segment<2>(3) = r * x.segment<2>(3);
      y(2) += alpha;
      y(5) += alpha;
      const TwoCars::State ydot = game.f(y, u, v);
      CHECK((ydot.head<2>() - r * xdot.head<2>()).norm() < 1e-13);
      CHECK((ydot.segment<2>(3) - r * xdot.segment<2>(3)).norm() < 1e-13);
      CHECK(ydot(2) == Approx(xdot(2)).epsilon(1e-14));
      CHECK(ydot(5) == Approx(xdot(5)).epsilon(1e-14));
    }
    SECTION("disturbed car: reflection flips steering and disturbance") {
      const DisturbedCar car({0.9, 1.0, 0.6, 0.3});
      const Eigen::Vector3d x(d(rng), d(rng), angle(rng));
      const Eigen::Vector2d u(unit(rng), 0.6 * unit(rng));
      const Scalar1 gamma(0.3 * unit(rng));
      const Eigen::Vector3d xdot = car.f(x, u, gamma);
      const Eigen::Vector3d mdot = car.f(Eigen::Vector3d(x(0), -x(1), -x(2)), Eigen::Vector2d(u(0), -u(1)), Scalar1(-gamma(0)));
      CHECK((mdot - Eigen::Vector3d(xdot(0), -xdot(1), -xdot(2))).norm() < 1e-14);
    }
  }
}

TEST_CASE("Disturbed car (13.202): nature adds to the steering angle", "[h3][games]") {
  const double wheelbase = 0.9;
  const DisturbedCar car({wheelbase, 1.0, 0.6, 0.3});
  const Eigen::Vector3d x0(0.2, -0.4, 0.8);
  // theta' = (u_s / L) tan(u_phi + gamma), the simple car (13.15) with steering u_phi + gamma.
  const Eigen::Vector2d u(0.8, 0.4);
  const Eigen::Vector3d xdot = car.f(x0, u, Scalar1(-0.25));
  CHECK(xdot(0) == Approx(0.8 * std::cos(0.8)).epsilon(1e-14));
  CHECK(xdot(1) == Approx(0.8 * std::sin(0.8)).epsilon(1e-14));
  CHECK(xdot(2) == Approx(0.8 / wheelbase * std::tan(0.15)).epsilon(1e-14));
  // A constant disturbance (a systematic error) bends the path onto the circle of steering
  // u_phi + gamma; the extreme disturbances bound the heading reached (the forward projection).
  const double T = 2.0;
  double previous_heading = -1e300;
  for (const double gamma : {-0.3, -0.1, 0.0, 0.2, 0.3}) {
    const WithFixedOpponent<DisturbedCar> sys(car, Scalar1(gamma));
    const auto final_state = advance(tight, sys, x0, u, T, 0.1);
    const Eigen::Vector3d expected = car_pose(x0, 0.8, 0.4 + gamma, wheelbase, T);
    CHECK((final_state.head<2>() - expected.head<2>()).norm() < 1e-9);
    CHECK(wrap_angle(final_state(2) - expected(2)) == Approx(0.0).margin(1e-9));
    // The heading rate grows with gamma (tan is increasing), so the headings reachable under
    // Theta lie between those of gamma = -theta_max and gamma = +theta_max.
    const double heading = x0(2) + car.f(final_state, u, Scalar1(gamma))(2) * T;
    CHECK(heading > previous_heading);
    previous_heading = heading;
  }
}

TEST_CASE("Two cars (13.207): each car follows its own closed-form arc", "[h3][games]") {
  const TwoCars game({0.7, 1.3, 1.0, 2.0, 0.5, 0.3});
  TwoCars::State x0;
  x0 << 0, 0, 0.5, 3, 1, -2.0;
  const Eigen::Vector2d u(0.9, -0.45), v(-1.5, 0.25);
  const auto final_state = advance(tight, WithFixedOpponent<TwoCars>(game, v), x0, u, 3.0, 0.1);
  const Eigen::Vector3d car1 = car_pose(x0.head<3>(), 0.9, -0.45, 0.7, 3.0);
  const Eigen::Vector3d car2 = car_pose(x0.tail<3>(), -1.5, 0.25, 1.3, 3.0);
  CHECK((final_state.head<2>() - car1.head<2>()).norm() < 1e-9);
  CHECK((final_state.segment<2>(3) - car2.head<2>()).norm() < 1e-9);
  CHECK(wrap_angle(final_state(2) - car1(2)) == Approx(0.0).margin(1e-9));
  CHECK(wrap_angle(final_state(5) - car2(2)) == Approx(0.0).margin(1e-9));
  // P2's view: u fixed, v is the action; the same trajectory.
  const auto same = advance(tight, WithFixedPlayer<TwoCars>(game, u), x0, v, 3.0, 0.1);
  CHECK((same - final_state).norm() < 1e-12);
}

TEST_CASE("Games: action sets, names, topology and the fixed-opponent adapters", "[h3][games]") {
  CHECK(chauffeur.action_set().lower()(0) == -0.6);
  CHECK(chauffeur.action_set().upper()(0) == 0.6);
  CHECK(chauffeur.opponent_action_set().lower()(0) == 0.0);
  CHECK(chauffeur.opponent_action_set().upper()(0) == Approx(2 * pi));
  CHECK(chauffeur.state_names() == std::vector<std::string>{"x1", "y1", "theta1", "x2", "y2"});
  CHECK(chauffeur.opponent_action_names() == std::vector<std::string>{"theta2"});
  for (int i = 0; i < 5; ++i) CHECK(chauffeur.topology().is_angle(i) == (i == 2));
  CHECK(chauffeur.turning_radius() == Approx(0.8 / std::tan(0.6)));

  const TwoCars dubins({1.0, 1.0, 1.0, 0.8, 0.5, 0.4, true});
  CHECK(dubins.action_set().lower() == Eigen::Vector2d(1.0, -0.5));
  CHECK(dubins.opponent_action_set().lower() == Eigen::Vector2d(0.8, -0.4));
  CHECK(dubins.opponent_action_set().upper() == Eigen::Vector2d(0.8, 0.4));
  CHECK_FALSE(dubins.action_set().contains(Eigen::Vector2d(-1.0, 0.0)));
  const TwoCars free_speed;
  CHECK(free_speed.action_set().contains(Eigen::Vector2d(-1.0, 0.0)));
  CHECK(free_speed.opponent_action_names() == std::vector<std::string>{"v_s", "v_phi"});
  for (int i = 0; i < 6; ++i) CHECK(free_speed.topology().is_angle(i) == (i == 2 || i == 5));

  const DisturbedCar car;
  CHECK(car.opponent_action_set().upper()(0) == 0.1);
  CHECK(car.opponent_action_names() == std::vector<std::string>{"gamma"});

  // The adapters: the System view of a game, checked by the simulator.
  const WithFixedOpponent<HomicidalChauffeur> sys(chauffeur, Scalar1(1.0));
  CHECK(sys.action_names() == std::vector<std::string>{"u_phi"});
  const WithFixedPlayer<HomicidalChauffeur> evader(chauffeur, Scalar1(0.2));
  CHECK(evader.action_names() == std::vector<std::string>{"theta2"});
  CHECK(evader.action_set().upper()(0) == Approx(2 * pi));
  HomicidalChauffeur::State x0 = HomicidalChauffeur::State::Zero();
  ActionTrajectory<1> outside;
  outside.append(Scalar1(0.7), 1.0);
  CHECK_THROWS_WITH(simulate_named(sys, x0, outside, "rk4", 0.1), Catch::Contains("outside the action set"));
  ActionTrajectory<1> run;
  run.append(Scalar1(3.0), 2.0);
  const auto evader_final = simulate_named(evader, x0, run, "rk4", 0.01).final_state();
  CHECK((evader_final.tail<2>() - 0.8 * Eigen::Vector2d(std::cos(3.0), std::sin(3.0))).norm() < 1e-12);
  const Eigen::Vector3d pursuer = car_pose(Eigen::Vector3d::Zero(), 1.0, 0.2, 0.8, 2.0);
  CHECK((evader_final.head<2>() - pursuer.head<2>()).norm() < 1e-7);  // RK4, h = 0.01
}

TEST_CASE("Games reject bad parameters and out-of-range fixed actions", "[h3][games][errors]") {
  using systems::HomicidalChauffeurParameters;
  CHECK_THROWS_WITH(HomicidalChauffeur({1.0, 1.0}), Catch::Contains("evader_speed must be below pursuer_speed"));
  CHECK_THROWS_WITH(HomicidalChauffeur({-1.0, 0.5}), Catch::Contains("pursuer_speed must be positive"));
  CHECK_THROWS_WITH(HomicidalChauffeur({1.0, -0.5}), Catch::Contains("evader_speed must be non-negative"));
  CHECK_THROWS_WITH(HomicidalChauffeur({1.0, 0.5, 0.0}), Catch::Contains("wheelbase must be positive"));
  CHECK_THROWS_WITH(HomicidalChauffeur({1.0, 0.5, 1.0, pi / 2}), Catch::Contains("max_steer must lie in (0, pi/2)"));
  CHECK_THROWS_WITH(HomicidalChauffeur({1.0, 0.5, 1.0, 0.5, 0.0}), Catch::Contains("capture_radius must be positive"));
  CHECK_THROWS_WITH(DisturbedCar({1.0, 1.0, 1.0, 0.6}), Catch::Contains("max_steer + max_disturbance must be below pi/2"));
  CHECK_THROWS_WITH(DisturbedCar({1.0, 1.0, 0.5, 0.0}), Catch::Contains("max_disturbance must lie in (0, pi/2)"));
  CHECK_THROWS_WITH(DisturbedCar({1.0, 0.0}), Catch::Contains("max_speed must be positive"));
  CHECK_THROWS_WITH(TwoCars({1.0, -1.0}), Catch::Contains("wheelbase2 must be positive"));
  CHECK_THROWS_WITH(TwoCars({1.0, 1.0, 1.0, 1.0, 0.5, 2.0}), Catch::Contains("max_steer2 must lie in (0, pi/2)"));
  CHECK_THROWS_WITH((WithFixedOpponent<HomicidalChauffeur>(chauffeur, Scalar1(-0.1))),
                    Catch::Contains("v lies outside the opponent's action set V"));
  CHECK_THROWS_WITH((WithFixedOpponent<DisturbedCar>(DisturbedCar(), Scalar1(std::nan("")))),
                    Catch::Contains("v must be finite"));
  CHECK_THROWS_WITH((WithFixedPlayer<TwoCars>(TwoCars(), Eigen::Vector2d(0.0, 0.9))),
                    Catch::Contains("u lies outside the player's action set U"));
}
