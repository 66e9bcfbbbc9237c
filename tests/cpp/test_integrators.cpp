// The system simulator against mathematics: closed forms, convergence orders, conservation laws
// and time reversal (Section 14.3.2; Implementation 8 of Chapter 14, L2769).
#include <catch2/catch.hpp>

#include <kinoplan/kinoplan.hpp>

using namespace kinoplan;
using systems::IntegratorChain;
using systems::Pendulum;
using systems::Unicycle;

namespace {

template <int M>
ActionTrajectory<M> constant(const Eigen::Matrix<double, M, 1>& u, double duration) {
  ActionTrajectory<M> a;
  a.append(u, duration);
  return a;
}

template <class S, class I>
typename S::State final_state(const S& sys, const typename S::State& x0, const ActionTrajectoryOf<S>& u,
                              I&& integrator, double step) {
  return simulate(sys, x0, u, integrator, step).final_state();
}

// Pendulum from (1 rad, 0) over 2 s: a genuinely nonlinear solution with no closed form.
const Pendulum pendulum{};
const Eigen::Vector2d pendulum_x0(1.0, 0.0);
const auto pendulum_u = constant<1>(Eigen::Matrix<double, 1, 1>(0.0), 2.0);

Eigen::Vector2d pendulum_reference() {
  Cvode cvode(CvodeMethod::bdf, 1e-13, 1e-15);
  return final_state(pendulum, pendulum_x0, pendulum_u, cvode, 0.1);
}

}  // namespace

TEST_CASE("Euler's global error halves and RK4's drops 16-fold when the step halves (pendulum)",
          "[integrators][convergence]") {
  const Eigen::Vector2d reference = pendulum_reference();
  auto error = [&](auto integrator, double h) {
    return (final_state(pendulum, pendulum_x0, pendulum_u, integrator, h) - reference).norm();
  };
  const double euler_ratio = error(Euler{}, 0.002) / error(Euler{}, 0.001);
  const double rk4_ratio = error(RK4{}, 0.02) / error(RK4{}, 0.01);
  INFO("Euler ratio " << euler_ratio << ", RK4 ratio " << rk4_ratio);
  CHECK(euler_ratio == Approx(2.0).epsilon(0.05));
  CHECK(rk4_ratio == Approx(16.0).epsilon(0.05));
  // Both methods approach the same solution that CVODE computes.
  CHECK(error(RK4{}, 0.001) < 1e-10);
}

TEST_CASE("Adaptive RK45 and CVODE meet their tolerances on the pendulum", "[integrators]") {
  const Eigen::Vector2d reference = pendulum_reference();
  for (double tol : {1e-6, 1e-9}) {
    RK45 rk45(tol, tol * 1e-2);
    Cvode bdf(CvodeMethod::bdf, tol, tol * 1e-2), adams(CvodeMethod::adams, tol, tol * 1e-2);
    const double scale = 100 * tol;  // global error ~ tolerance times a modest amplification
    CHECK((final_state(pendulum, pendulum_x0, pendulum_u, rk45, 0.1) - reference).norm() < scale);
    CHECK((final_state(pendulum, pendulum_x0, pendulum_u, bdf, 0.1) - reference).norm() < scale);
    CHECK((final_state(pendulum, pendulum_x0, pendulum_u, adams, 0.1) - reference).norm() < scale);
  }
}

TEST_CASE("Euler vs RK4 vs analytic on single double and triple integrators", "[integrators]") {
  const double u = 0.7, T = 3.0, h = 0.01;
  SECTION("single integrator q' = u: both exact") {
    IntegratorChain<1, 1> sys;
    Eigen::Matrix<double, 1, 1> x0(0.4);
    const auto a = constant<1>(Eigen::Matrix<double, 1, 1>(u), T);
    CHECK(final_state(sys, x0, a, Euler{}, h)(0) == Approx(0.4 + u * T).epsilon(1e-13));
    CHECK(final_state(sys, x0, a, RK4{}, h)(0) == Approx(0.4 + u * T).epsilon(1e-13));
  }
  SECTION("double integrator q'' = u: RK4 exact, Euler off by exactly u T h / 2") {
    IntegratorChain<2, 1> sys;
    const Eigen::Vector2d x0(0.4, -0.2);
    const auto a = constant<1>(Eigen::Matrix<double, 1, 1>(u), T);
    const Eigen::Vector2d exact(0.4 - 0.2 * T + u * T * T / 2, -0.2 + u * T);
    CHECK((final_state(sys, x0, a, RK4{}, h) - exact).norm() < 1e-12);
    // Euler: q_n = q0 + v0 t + u h^2 n (n - 1) / 2 = exact - u t h / 2; v_n is exact.
    const Eigen::Vector2d euler = final_state(sys, x0, a, Euler{}, h);
    CHECK(euler(0) - exact(0) == Approx(-u * T * h / 2).epsilon(1e-9));
    CHECK(euler(1) == Approx(exact(1)).epsilon(1e-13));
  }
  SECTION("triple integrator q''' = u: RK4 exact (cubic), Euler first order") {
    IntegratorChain<3, 1> sys;
    const Eigen::Vector3d x0(1.0, 0.5, -0.3);
    const auto a = constant<1>(Eigen::Matrix<double, 1, 1>(u), T);
    const Eigen::Vector3d exact(1.0 + 0.5 * T - 0.3 * T * T / 2 + u * T * T * T / 6,
                                0.5 - 0.3 * T + u * T * T / 2, -0.3 + u * T);
    CHECK((final_state(sys, x0, a, RK4{}, h) - exact).norm() < 1e-12);
    const double e1 = (final_state(sys, x0, a, Euler{}, h) - exact).norm();
    const double e2 = (final_state(sys, x0, a, Euler{}, h / 2) - exact).norm();
    CHECK(e1 / e2 == Approx(2.0).epsilon(0.02));
  }
}

TEST_CASE("exact integration matches the double integrator's closed form to 1e-12", "[integrators]") {
  IntegratorChain<2, 2> sys(2, 2, 2.0);
  Eigen::Vector4d x0(0.5, -1.0, 0.3, 0.8);  // (q1, q2, q1', q2')
  ActionTrajectory<2> a;
  a.append(Eigen::Vector2d(1.0, -2.0), 0.7);
  a.append(Eigen::Vector2d(-1.5, 0.5), 1.3);
  ExactLinear exact;
  const auto traj = simulate(sys, x0, a, exact, 0.05);
  // Closed form, piece by piece: q(t) = q0 + v0 t + u t^2 / 2, v(t) = v0 + u t.
  Eigen::Vector2d q = x0.head<2>(), v = x0.tail<2>();
  for (const auto& s : a.segments()) {
    q += v * s.duration + s.action * s.duration * s.duration / 2;
    v += s.action * s.duration;
  }
  CHECK((traj.final_state().head<2>() - q).norm() < 1e-12);
  CHECK((traj.final_state().tail<2>() - v).norm() < 1e-12);
  // Every intermediate sample as well.
  for (std::size_t k = 0; k < traj.size(); ++k) {
    const double t = traj.times()[k];
    if (t > 0.7) continue;
    const Eigen::Vector2d qk = x0.head<2>() + x0.tail<2>() * t + Eigen::Vector2d(1.0, -2.0) * t * t / 2;
    CHECK((traj.states()[k].head<2>() - qk).norm() < 1e-12);
  }
}

namespace {
// Damped oscillator x'' + 2 zeta w x' + w^2 x = u as a linear system, with its closed form.
struct DampedOscillator {
  using State = Eigen::Vector2d;
  using Action = Eigen::Matrix<double, 1, 1>;
  double w = 2.0, zeta = 0.1;
  Topology topology_{2};
  ActionSet<1> actions_{Action(-10.0), Action(10.0)};
  Eigen::Matrix2d A() const { return (Eigen::Matrix2d() << 0, 1, -w * w, -2 * zeta * w).finished(); }
  Eigen::Vector2d B() const { return {0, 1}; }
  State f(const State& x, const Action& u) const { return A() * x + B() * u(0); }
  const Topology& topology() const { return topology_; }
  const ActionSet<1>& action_set() const { return actions_; }
  State configuration(const State& x) const { return x; }
  int state_dim() const { return 2; }
  int action_dim() const { return 1; }
  std::vector<std::string> state_names() const { return {"x", "x_dot"}; }
  std::vector<std::string> action_names() const { return {"u"}; }
  // Underdamped response from (x0, v0) under constant u: about the equilibrium u / w^2.
  State solution(const State& x0, double u, double t) const {
    const double wd = w * std::sqrt(1 - zeta * zeta), s = zeta * w, xe = u / (w * w);
    const double c1 = x0(0) - xe, c2 = (x0(1) + s * c1) / wd;
    const double e = std::exp(-s * t);
    return {xe + e * (c1 * std::cos(wd * t) + c2 * std::sin(wd * t)),
            e * ((-s * c1 + wd * c2) * std::cos(wd * t) + (-s * c2 - wd * c1) * std::sin(wd * t))};
  }
};
static_assert(LinearSystem<DampedOscillator>);
}  // namespace

TEST_CASE("exact RK45 and CVODE against the damped oscillator's closed form", "[integrators]") {
  DampedOscillator sys;
  const Eigen::Vector2d x0(1.0, -0.5);
  const auto a = constant<1>(Eigen::Matrix<double, 1, 1>(3.0), 5.0);
  const Eigen::Vector2d truth = sys.solution(x0, 3.0, 5.0);
  ExactLinear exact;
  RK45 rk45(1e-10, 1e-12);
  Cvode bdf(CvodeMethod::bdf, 1e-10, 1e-12), adams(CvodeMethod::adams, 1e-10, 1e-12);
  CHECK((final_state(sys, x0, a, exact, 0.1) - truth).norm() < 1e-12);
  CHECK((final_state(sys, x0, a, rk45, 0.1) - truth).norm() < 1e-8);
  CHECK((final_state(sys, x0, a, bdf, 0.1) - truth).norm() < 1e-7);
  CHECK((final_state(sys, x0, a, adams, 0.1) - truth).norm() < 1e-7);
}

TEST_CASE("unicycle follows its circle of radius u_s / u_omega", "[integrators][unicycle]") {
  Unicycle unicycle;
  const double us = 1.0, w = 0.5, T = 4.0, theta0 = 0.3;
  const auto a = constant<2>(Eigen::Vector2d(us, w), T);
  const Eigen::Vector3d x0(1.0, 2.0, theta0);
  const double theta = theta0 + w * T;
  const Eigen::Vector3d exact(1.0 + us / w * (std::sin(theta) - std::sin(theta0)),
                              2.0 - us / w * (std::cos(theta) - std::cos(theta0)), wrap_angle(theta));
  RK4 rk4;
  const auto traj = simulate(unicycle, x0, a, rk4, 0.01);
  CHECK((traj.final_state() - exact).norm() < 1e-10);
  const Eigen::Vector2d centre(1.0 - us / w * std::sin(theta0), 2.0 + us / w * std::cos(theta0));
  for (const auto& x : traj.states()) CHECK((x.head<2>() - centre).norm() == Approx(us / w).epsilon(1e-10));
}

TEST_CASE("forward then reverse simulation returns to the start (14.20)", "[integrators][reverse]") {
  Unicycle unicycle({2.0, 2.0});
  ActionTrajectory<2> a;
  a.append(Eigen::Vector2d(1.0, 0.8), 1.2);
  a.append(Eigen::Vector2d(-0.5, -2.0), 0.9);
  a.append(Eigen::Vector2d(2.0, 0.0), 0.4);
  const Eigen::Vector3d x0(0.2, -0.4, 3.0);
  RK4 rk4;
  const auto forward = simulate(unicycle, x0, a, rk4, 0.001);
  const auto backward = simulate(unicycle, forward.final_state(), a.reversed(), rk4, 0.001, true);
  CHECK(unicycle.topology().distance(backward.final_state(), x0) < 1e-9);
  CHECK(backward.times().back() == Approx(-a.duration()));
  // The backward trajectory retraces the forward one: its state at -t equals forward at T - t.
  CHECK(unicycle.topology().distance(backward.at(-1.0), forward.at(a.duration() - 1.0)) < 1e-6);

  Pendulum damped({1.0, 1.0, 9.81, 0.3});
  const auto pu = constant<1>(Eigen::Matrix<double, 1, 1>(0.5), 1.5);
  RK45 rk45(1e-11, 1e-13);
  const auto pf = simulate(damped, Eigen::Vector2d(0.4, 1.0), pu, rk45, 0.01);
  const auto pb = simulate(damped, pf.final_state(), pu.reversed(), rk45, 0.01, true);
  CHECK((pb.final_state() - Eigen::Vector2d(0.4, 1.0)).norm() < 1e-8);

  IntegratorChain<2, 1> chain;
  ExactLinear exact;
  const auto cu = constant<1>(Eigen::Matrix<double, 1, 1>(-1.0), 2.0);
  const auto cf = simulate(chain, Eigen::Vector2d(1.0, 2.0), cu, exact, 0.1);
  const auto cb = simulate(chain, cf.final_state(), cu.reversed(), exact, 0.1, true);
  CHECK((cb.final_state() - Eigen::Vector2d(1.0, 2.0)).norm() < 1e-12);
}

TEST_CASE("angles wrap into the half-open interval from -pi to pi along the whole trajectory", "[integrators][topology]") {
  Unicycle unicycle;
  const auto a = constant<2>(Eigen::Vector2d(0.0, 1.0), 10.0);
  for (auto name : {"euler", "rk4", "rk45", "cvode"}) {
    const auto traj = simulate_named(unicycle, Eigen::Vector3d(0, 0, 0), a, name, 0.05);
    for (const auto& x : traj.states()) {
      CHECK(x(2) > -pi);
      CHECK(x(2) <= pi);
    }
    CHECK(traj.final_state()(2) == Approx(wrap_angle(10.0)).margin(1e-6));
  }
  // A pendulum spun fast enough to go over the top keeps theta wrapped as well.
  const auto p = simulate_named(pendulum, Eigen::Vector2d(0.0, 8.0),
                                constant<1>(Eigen::Matrix<double, 1, 1>(0.0), 5.0), "rk4", 0.01);
  double turns = 0;
  for (std::size_t k = 1; k < p.size(); ++k) {
    CHECK(std::abs(p.states()[k](0)) <= pi);
    if (p.states()[k - 1](0) > 2.0 && p.states()[k](0) < -2.0) ++turns;
  }
  CHECK(turns >= 2);
}

TEST_CASE("pendulum energy is conserved without drag or thrust", "[integrators][pendulum]") {
  const Eigen::Vector2d x0(2.5, 0.3);
  RK4 rk4;
  const auto traj = simulate(pendulum, x0, constant<1>(Eigen::Matrix<double, 1, 1>(0.0), 10.0), rk4, 0.001);
  const double e0 = pendulum.energy(x0);
  double worst = 0;
  for (const auto& x : traj.states()) worst = std::max(worst, std::abs(pendulum.energy(x) - e0));
  CHECK(worst < 1e-9 * std::abs(e0) + 1e-9);
  // With drag the energy decreases monotonically: dE/dt = -k L^2 theta'^2.
  Pendulum damped({1.0, 1.0, 9.81, 0.5});
  const auto d = simulate(damped, x0, constant<1>(Eigen::Matrix<double, 1, 1>(0.0), 5.0), rk4, 0.001);
  for (std::size_t k = 1; k < d.size(); ++k) CHECK(damped.energy(d.states()[k]) <= damped.energy(d.states()[k - 1]) + 1e-12);
}

TEST_CASE("dynamic-size systems simulate like fixed-size ones", "[integrators]") {
  IntegratorChain<> dynamic_chain(3, 2);
  IntegratorChain<3, 2> fixed_chain;
  Eigen::VectorXd x0(6);
  x0 << 1, 2, 3, 4, 5, 6;
  ActionTrajectory<Eigen::Dynamic> ad;
  ad.append(Eigen::Vector2d(0.3, -0.2), 1.0);
  ActionTrajectory<2> af;
  af.append(Eigen::Vector2d(0.3, -0.2), 1.0);
  RK4 rk4;
  const auto xd = simulate(dynamic_chain, x0, ad, rk4, 0.1).final_state();
  const auto xf = simulate(fixed_chain, Eigen::Matrix<double, 6, 1>(x0), af, rk4, 0.1).final_state();
  CHECK((xd - xf).norm() < 1e-14);
}

TEST_CASE("transition matrices of the double integrator", "[integrators]") {
  // Phi(h) = [[1, h], [0, 1]], Gamma(h) = [h^2 / 2, h] for q'' = u.
  IntegratorChain<2, 1> sys;
  ExactLinear exact;
  Eigen::MatrixXd phi, gamma;
  exact.transition_matrices(sys, 0.3, phi, gamma);
  CHECK((phi - (Eigen::Matrix2d() << 1, 0.3, 0, 1).finished()).norm() < 1e-15);
  CHECK((gamma - Eigen::Vector2d(0.045, 0.3)).norm() < 1e-15);
}
