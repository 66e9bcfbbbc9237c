// Lagrangian models (Section 13.4) against mathematics: structure of M and C, conservation of
// energy, the work of constant torques, an independent Euler-Lagrange derivation, the two-link arm
// as a special case of the planar chain, and the constrained particle on the sphere.
#include <catch2/catch.hpp>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <kinoplan/kinoplan.hpp>
#include "model_test_support.hpp"

using namespace kinoplan;
using systems::PlanarArm;
using systems::PlanarArmParameters;
using systems::SphereParticle;
using systems::SphereParticleParameters;
using systems::TwoLinkArm;
using systems::TwoLinkArmParameters;

using model_test::constant;
using model_test::rk4;
using model_test::tight;

namespace {


const TwoLinkArmParameters two_link_parameters{1.2, 0.55, 0.4, 1.5, 0.8, 0.12, 0.05, 9.81};
const TwoLinkArm two_link{two_link_parameters};

// The same arm as a planar chain: link 1 has length d1, the (unused) length of link 2 is arbitrary.
PlanarArm two_link_as_chain() {
  const auto& p = two_link_parameters;
  return PlanarArm({{p.d1, 0.9}, {p.l1, p.l2}, {p.m1, p.m2}, {p.I1, p.I2}, p.gravity});
}

const PlanarArmParameters three_link_parameters{{1.0, 0.8, 0.6}, {0.45, 0.35, 0.3}, {1.2, 0.9, 0.5},
                                                 {0.08, 0.05, 0.02}, 9.81};

PlanarArm chain(int n) {
  PlanarArmParameters p;
  for (int i = 0; i < n; ++i) {
    p.link_lengths.push_back(1.0 - 0.07 * i);
    p.com_distances.push_back(0.4 - 0.02 * i);
    p.masses.push_back(1.0 + 0.1 * i);
    p.inertias.push_back(0.05 + 0.01 * i);
  }
  return PlanarArm(p);
}


// A random configuration, velocity or state of the right size for the system.
template <class Vector>
Vector random_vector(std::mt19937& rng, int n, double scale) {
  std::uniform_real_distribution<double> d(-scale, scale);
  Vector v = zero_vector<Vector>(n);
  for (int i = 0; i < n; ++i) v(i) = d(rng);
  return v;
}

// Max-norm of a difference relative to the size of the reference.
template <class A, class B>
double relative_error(const A& a, const B& b) {
  return (a - b).cwiseAbs().maxCoeff() / std::max(1.0, b.cwiseAbs().maxCoeff());
}

// --- An independent Lagrangian of a planar chain, written from the geometry alone ------------
// Link i: absolute angle phi_i = theta_1 + ... + theta_i, centre of mass
// c_i = sum_{j<i} a_j e(phi_j) + l_i e(phi_i), velocity c_i' = sum_{j<i} a_j phi_j' e'(phi_j) +
// l_i phi_i' e'(phi_i) with e' = (-sin, cos). L = sum_i m_i |c_i'|^2 / 2 + I_i phi_i'^2 / 2 - m_i g c_i,y.
struct ChainGeometry {
  std::vector<double> a, l, m, I;
  double g;

  double lagrangian(const Eigen::VectorXd& q, const Eigen::VectorXd& qdot) const {
    const int n = static_cast<int>(q.size());
    double phi = 0.0, phidot = 0.0, kinetic = 0.0, potential = 0.0;
    Eigen::Vector2d joint(0, 0), joint_velocity(0, 0);
    for (int i = 0; i < n; ++i) {
      const auto s = static_cast<std::size_t>(i);
      phi += q(i);
      phidot += qdot(i);
      const Eigen::Vector2d e(std::cos(phi), std::sin(phi)), e_perp(-std::sin(phi), std::cos(phi));
      const Eigen::Vector2d c = joint + l[s] * e;
      const Eigen::Vector2d c_velocity = joint_velocity + l[s] * phidot * e_perp;
      kinetic += 0.5 * m[s] * c_velocity.squaredNorm() + 0.5 * I[s] * phidot * phidot;
      potential += m[s] * g * c.y();
      joint += a[s] * e;
      joint_velocity += a[s] * phidot * e_perp;
    }
    return kinetic - potential;
  }

  // (dL/dq', dL/dq) by central differences. L is quadratic in q', so the central difference in q'
  // is exact for any step: a unit step keeps the rounding at eps |L|.
  std::pair<Eigen::VectorXd, Eigen::VectorXd> gradients(const Eigen::VectorXd& q, const Eigen::VectorXd& qdot) const {
    const Eigen::Index n = q.size();
    const double h = 1e-5;
    Eigen::VectorXd momentum(n), force(n);
    for (Eigen::Index i = 0; i < n; ++i) {
      Eigen::VectorXd plus = qdot, minus = qdot;
      plus(i) += 1.0;
      minus(i) -= 1.0;
      momentum(i) = (lagrangian(q, plus) - lagrangian(q, minus)) / 2.0;
      Eigen::VectorXd qp = q, qm = q;
      qp(i) += h;
      qm(i) -= h;
      force(i) = (lagrangian(qp, qdot) - lagrangian(qm, qdot)) / (2 * h);
    }
    return {momentum, force};
  }
};

// Residual of the Euler-Lagrange equation with actions (13.136), d/dt dL/dq' - dL/dq - u, along a
// trajectory of the model simulated with RK45 at tight tolerance; d/dt by the seven-point central
// stencil (truncation ~ dt^6 / 140 times the seventh derivative). Returned relative to the
// largest of the terms.
template <class S>
double euler_lagrange_residual(const S& sys, const ChainGeometry& geometry, const typename S::State& x0,
                               const typename S::Action& u) {
  const int n = sys.action_dim();
  const double dt = 0.0005;
  RK45 rk45(1e-12, 1e-13);
  const auto trajectory = simulate(sys, x0, constant<S::Action::RowsAtCompileTime>(u, 1.0), rk45, dt);
  const auto& states = trajectory.states();
  auto momentum = [&](std::size_t k) {
    const Eigen::VectorXd x = states[k];
    return geometry.gradients(x.head(n), x.tail(n)).first;
  };
  double worst = 0.0, scale = 1.0;
  for (std::size_t k = 3; k + 3 < states.size(); k += 37) {
    const Eigen::VectorXd x = states[k];
    const Eigen::VectorXd momentum_rate =
        (-momentum(k - 3) + 9.0 * momentum(k - 2) - 45.0 * momentum(k - 1) + 45.0 * momentum(k + 1) -
         9.0 * momentum(k + 2) + momentum(k + 3)) /
        (60.0 * dt);
    const Eigen::VectorXd force = geometry.gradients(x.head(n), x.tail(n)).second;
    const Eigen::VectorXd residual = momentum_rate - force - Eigen::VectorXd(u);
    worst = std::max(worst, residual.cwiseAbs().maxCoeff());
    scale = std::max({scale, momentum_rate.cwiseAbs().maxCoeff(), force.cwiseAbs().maxCoeff()});
  }
  return worst / scale;
}

}  // namespace

TEST_CASE("Arm mass matrices are symmetric positive definite and give the kinetic energy of the links",
          "[h3][lagrangian]") {
  std::mt19937 rng(7);
  for (int n : {1, 3, 5, 8}) {
    const PlanarArm arm = chain(n);
    for (int trial = 0; trial < 10; ++trial) {
      const auto q = random_vector<PlanarArm::Configuration>(rng, n, pi);
      const auto qdot = random_vector<PlanarArm::Configuration>(rng, n, 2.0);
      const Eigen::MatrixXd m = arm.mass_matrix(q);
      CHECK((m - m.transpose()).cwiseAbs().maxCoeff() < 1e-14);
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(m);
      CHECK(eigen.eigenvalues().minCoeff() > 0.0);
      // q'^T M q' / 2 = sum_i m_i |c_i'|^2 / 2 + I_i phi_i'^2 / 2 with c_i' = d/ds c_i(q + s q') by
      // central differences (13.126).
      double kinetic = 0.0, phidot = 0.0;
      const double h = 1e-6;
      for (int i = 0; i < n; ++i) {
        const auto s = static_cast<std::size_t>(i);
        const Eigen::Vector2d velocity =
            (arm.center_of_mass(q + h * qdot, i) - arm.center_of_mass(q - h * qdot, i)) / (2 * h);
        phidot += qdot(i);
        kinetic += 0.5 * arm.parameters().masses[s] * velocity.squaredNorm() +
                   0.5 * arm.parameters().inertias[s] * phidot * phidot;
        // The link Jacobian itself: c_i' = Jv_i q'.
        CHECK((arm.com_jacobian(q, i) * qdot - velocity).norm() < 1e-8);
      }
      CHECK(0.5 * qdot.dot(m * qdot) == Approx(kinetic).epsilon(1e-9).margin(1e-9));
    }
  }
  std::mt19937 rng2(11);
  for (int trial = 0; trial < 10; ++trial) {
    const auto q = random_vector<Eigen::Vector2d>(rng2, 2, pi);
    const Eigen::Matrix2d m = two_link.mass_matrix(q);
    CHECK(m(0, 1) == m(1, 0));
    CHECK(m.determinant() > 0.0);
    CHECK(m(0, 0) > 0.0);
  }
}

TEST_CASE("Analytic dM/dq matches finite differences and Mdot - 2C is skew-symmetric", "[h3][lagrangian]") {
  std::mt19937 rng(3);
  auto check_arm = [&](const auto& arm, int n) {
    using Configuration = typename std::decay_t<decltype(arm)>::Configuration;
    for (int trial = 0; trial < 8; ++trial) {
      const auto q = random_vector<Configuration>(rng, n, pi);
      const auto qdot = random_vector<Configuration>(rng, n, 2.0);
      // Central differences with h = 1e-5: truncation ~ h^2 |M'''| / 6, rounding ~ eps |M| / h.
      const double h = 1e-5;
      const double tolerance = 1e-8 * std::max(1.0, Eigen::MatrixXd(arm.mass_matrix(q)).cwiseAbs().maxCoeff());
      Eigen::MatrixXd mdot = Eigen::MatrixXd::Zero(n, n);
      for (int p = 0; p < n; ++p) {
        Configuration qp = q, qm = q;
        qp(p) += h;
        qm(p) -= h;
        const Eigen::MatrixXd fd = (Eigen::MatrixXd(arm.mass_matrix(qp)) - Eigen::MatrixXd(arm.mass_matrix(qm))) / (2 * h);
        const Eigen::MatrixXd analytic = arm.mass_matrix_derivative(q, p);
        CHECK((fd - analytic).cwiseAbs().maxCoeff() < tolerance);
        mdot += analytic * qdot(p);
      }
      // Mdot = sum_p dM/dq_p q'_p is the derivative of M along q'.
      const Eigen::MatrixXd mdot_fd = (Eigen::MatrixXd(arm.mass_matrix(Configuration(q + h * qdot))) -
                                       Eigen::MatrixXd(arm.mass_matrix(Configuration(q - h * qdot)))) /
                                      (2 * h);
      CHECK((mdot - mdot_fd).cwiseAbs().maxCoeff() < tolerance * std::max(1.0, qdot.norm()));
      const Eigen::MatrixXd n_matrix = mdot - 2.0 * Eigen::MatrixXd(arm.coriolis(q, qdot));
      INFO("n = " << n);
      CHECK((n_matrix + n_matrix.transpose()).cwiseAbs().maxCoeff() < 1e-12 * std::max(1.0, mdot.norm()));
      // The Christoffel symbols are symmetric in their last two indices (c_ijk = c_ikj), so
      // C(q, a) b = C(q, b) a.
      const auto other = random_vector<Configuration>(rng, n, 2.0);
      CHECK(relative_error(Eigen::VectorXd(arm.coriolis(q, qdot) * other),
                           Eigen::VectorXd(arm.coriolis(q, other) * qdot)) < 1e-12);
    }
  };
  check_arm(two_link, 2);
  check_arm(chain(3), 3);
  check_arm(chain(8), 8);
}

TEST_CASE("The gravity vector is the gradient of the potential energy", "[h3][lagrangian]") {
  std::mt19937 rng(5);
  const PlanarArm arm(three_link_parameters);
  for (int trial = 0; trial < 5; ++trial) {
    PlanarArm::State x = random_vector<PlanarArm::State>(rng, 6, pi);
    Eigen::Vector4d y = random_vector<Eigen::Vector4d>(rng, 4, pi);
    const double h = 1e-6;
    for (int i = 0; i < 3; ++i) {
      PlanarArm::State xp = x, xm = x;
      xp(i) += h;
      xm(i) -= h;
      CHECK(arm.gravity(x.head(3))(i) ==
            Approx((arm.potential_energy(xp) - arm.potential_energy(xm)) / (2 * h)).margin(1e-7));
    }
    for (int i = 0; i < 2; ++i) {
      Eigen::Vector4d yp = y, ym = y;
      yp(i) += h;
      ym(i) -= h;
      CHECK(two_link.gravity(y.head<2>())(i) ==
            Approx((two_link.potential_energy(yp) - two_link.potential_energy(ym)) / (2 * h)).margin(1e-7));
    }
  }
}

TEST_CASE("PlanarArm with two links is the two-link manipulator of Example 13.13", "[h3][lagrangian]") {
  const PlanarArm arm = two_link_as_chain();
  std::mt19937 rng(13);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Vector4d x = random_vector<Eigen::Vector4d>(rng, 4, pi);
    const Eigen::Vector2d u = random_vector<Eigen::Vector2d>(rng, 2, 5.0);
    const PlanarArm::State xa = x;
    const PlanarArm::Action ua = u;
    const Eigen::Vector2d q = x.head<2>(), qdot = x.tail<2>();
    CHECK(relative_error(Eigen::MatrixXd(arm.mass_matrix(q)), Eigen::MatrixXd(two_link.mass_matrix(q))) < 1e-13);
    CHECK(relative_error(Eigen::MatrixXd(arm.coriolis(q, qdot)), Eigen::MatrixXd(two_link.coriolis(q, qdot))) < 1e-13);
    CHECK(relative_error(Eigen::VectorXd(arm.gravity(q)), Eigen::VectorXd(two_link.gravity(q))) < 1e-13);
    CHECK(relative_error(Eigen::VectorXd(arm.f(xa, ua)), Eigen::VectorXd(two_link.f(x, u))) < 1e-12);
    CHECK(arm.energy(xa) == Approx(two_link.energy(x)).epsilon(1e-13));
    for (int p = 0; p < 2; ++p)
      CHECK(relative_error(Eigen::MatrixXd(arm.mass_matrix_derivative(q, p)),
                           Eigen::MatrixXd(two_link.mass_matrix_derivative(q, p))) < 1e-13);
  }
  CHECK(arm.state_names() == two_link.state_names());
  CHECK(arm.action_names() == two_link.action_names());
}

TEST_CASE("Two-link arm: f solves (13.161) corrected, written out term by term", "[h3][lagrangian]") {
  const auto& p = two_link_parameters;
  std::mt19937 rng(17);
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::Vector4d x = random_vector<Eigen::Vector4d>(rng, 4, pi);
    const Eigen::Vector2d u = random_vector<Eigen::Vector2d>(rng, 2, 5.0);
    const Eigen::Vector4d xdot = two_link.f(x, u);
    const double t1 = x(0), t2 = x(1), w1 = x(2), w2 = x(3), a1 = xdot(2), a2 = xdot(3);
    const double m11 = p.I1 + p.m1 * p.l1 * p.l1 + p.I2 + p.m2 * (p.d1 * p.d1 + p.l2 * p.l2 + 2 * p.d1 * p.l2 * std::cos(t2));
    const double m12 = p.I2 + p.m2 * (p.l2 * p.l2 + p.d1 * p.l2 * std::cos(t2));
    const double m22 = p.I2 + p.m2 * p.l2 * p.l2;
    const double r = p.m2 * p.d1 * p.l2 * std::sin(t2);
    const double g1 = p.gravity * ((p.m1 * p.l1 + p.m2 * p.d1) * std::cos(t1) + p.m2 * p.l2 * std::cos(t1 + t2));
    const double g2 = p.gravity * p.m2 * p.l2 * std::cos(t1 + t2);
    CHECK(xdot(0) == w1);
    CHECK(xdot(1) == w2);
    CHECK(m11 * a1 + m12 * a2 - 2 * r * w1 * w2 - r * w2 * w2 + g1 == Approx(u(0)).margin(1e-11));
    CHECK(m12 * a1 + m22 * a2 + r * w1 * w1 + g2 == Approx(u(1)).margin(1e-11));
  }
}

TEST_CASE("PlanarArm f solves M q'' + C q' + g = u with the Christoffel C (13.142)", "[h3][lagrangian]") {
  // f evaluates C q' in O(n^2) from the centripetal accelerations; the Christoffel symbols give
  // the same vector.
  std::mt19937 rng(19);
  for (int n : {1, 3, 8}) {
    const PlanarArm arm = chain(n);
    for (int trial = 0; trial < 10; ++trial) {
      const auto x = random_vector<PlanarArm::State>(rng, 2 * n, pi);
      const auto u = random_vector<PlanarArm::Action>(rng, n, 5.0);
      const PlanarArm::Configuration q = x.head(n), qdot = x.tail(n);
      const PlanarArm::State xdot = arm.f(x, u);
      CHECK(xdot.head(n) == qdot);
      const Eigen::VectorXd lhs = Eigen::MatrixXd(arm.mass_matrix(q)) * Eigen::VectorXd(xdot.tail(n)) +
                                  Eigen::MatrixXd(arm.coriolis(q, qdot)) * Eigen::VectorXd(qdot) +
                                  Eigen::VectorXd(arm.gravity(q));
      INFO("n = " << n);
      CHECK(relative_error(lhs, Eigen::VectorXd(u)) < 1e-11);
    }
  }
}

TEST_CASE("Arms satisfy the Euler-Lagrange equation of an independently derived Lagrangian",
          "[h3][lagrangian]") {
  SECTION("two-link manipulator") {
    const auto& p = two_link_parameters;
    const ChainGeometry geometry{{p.d1, 1.0}, {p.l1, p.l2}, {p.m1, p.m2}, {p.I1, p.I2}, p.gravity};
    const double residual =
        euler_lagrange_residual(two_link, geometry, Eigen::Vector4d(0.3, -0.8, 1.0, -0.5), Eigen::Vector2d(2.0, -1.0));
    INFO("relative residual " << residual);
    CHECK(residual < 1e-8);
  }
  SECTION("three-link chain") {
    const auto& p = three_link_parameters;
    const PlanarArm arm(p);
    const ChainGeometry geometry{p.link_lengths, p.com_distances, p.masses, p.inertias, p.gravity};
    PlanarArm::State x0(6);
    x0 << 0.2, 0.7, -0.4, 0.5, -1.0, 0.8;
    PlanarArm::Action u(3);
    u << 3.0, -1.0, 0.5;
    const double residual = euler_lagrange_residual(arm, geometry, x0, u);
    INFO("relative residual " << residual);
    CHECK(residual < 1e-8);
  }
}

TEST_CASE("Arm energy is conserved without torques and changes by the work u . dq under constant torques",
          "[h3][lagrangian]") {
  auto check = [](const auto& arm, const auto& x0, const auto& u_zero, const auto& u) {
    RK45 rk45(1e-11, 1e-12);
    const auto free = simulate(arm, x0, constant<std::decay_t<decltype(u)>::RowsAtCompileTime>(u_zero, 5.0), rk45, 0.05);
    const double e0 = arm.energy(x0);
    double drift = 0.0;
    for (const auto& x : free.states()) drift = std::max(drift, std::abs(arm.energy(x) - e0));
    INFO("energy drift " << drift << " of " << e0);
    CHECK(drift < 1e-8 * std::max(1.0, std::abs(e0)));
    // dE/dt = q' . u (13.136): with u constant, E(T) - E(0) = u . (q(T) - q(0)), the angles
    // unwrapped along the trajectory.
    const auto forced = simulate(arm, x0, constant<std::decay_t<decltype(u)>::RowsAtCompileTime>(u, 3.0), rk45, 0.05);
    const int n = arm.action_dim();
    Eigen::VectorXd travelled = Eigen::VectorXd::Zero(n);
    const auto& states = forced.states();
    for (std::size_t k = 1; k < states.size(); ++k)
      for (int i = 0; i < n; ++i) travelled(i) += wrap_angle(states[k](i) - states[k - 1](i));
    const double work = Eigen::VectorXd(u).dot(travelled);
    CHECK(arm.energy(forced.final_state()) - e0 == Approx(work).margin(1e-7 * std::max(1.0, std::abs(work))));
  };
  check(two_link, Eigen::Vector4d(0.4, 1.1, 2.0, -1.5), Eigen::Vector2d(0, 0), Eigen::Vector2d(1.5, -0.7));
  const PlanarArm arm(three_link_parameters);
  PlanarArm::State x0(6);
  x0 << -0.3, 0.9, 0.4, 1.5, -2.0, 1.0;
  PlanarArm::Action zero = PlanarArm::Action::Zero(3), u(3);
  u << 1.0, 0.5, -0.3;
  check(arm, x0, zero, u);
}

TEST_CASE("A single-link arm is a compound pendulum", "[h3][lagrangian]") {
  // One link of mass m, centre of mass at l, inertia I about it: (I + m l^2) theta'' = u -
  // m g l cos theta, which with theta = phi - pi/2 (phi from the downward vertical) is the
  // pendulum (13.65) of length L = (I + m l^2) / (m l) and unit mass at zero drag.
  const double m = 2.0, l = 0.7, inertia = 0.1, g = 9.81;
  const PlanarArm arm({{1.0}, {l}, {m}, {inertia}, g});
  const double length = (inertia + m * l * l) / (m * l);
  const systems::Pendulum pendulum({length, 1.0, g, 0.0});
  PlanarArm::State x(2);
  x << -pi / 2 + 0.9, 0.0;
  const auto arm_final = advance(rk4, arm, x, PlanarArm::Action::Zero(1), 3.0, 0.001);
  const auto pendulum_final = advance(rk4, pendulum, Eigen::Vector2d(0.9, 0.0), Eigen::Matrix<double, 1, 1>(0.0), 3.0, 0.001);
  CHECK(wrap_angle(arm_final(0) + pi / 2 - pendulum_final(0)) == Approx(0.0).margin(1e-9));
  CHECK(arm_final(1) == Approx(pendulum_final(1)).margin(1e-9));
}

TEST_CASE("Particle on the sphere: stays on it, conserves energy, follows great circles", "[h3][lagrangian]") {
  const SphereParticle particle;  // m = 2, no gravity: Example 13.14
  const Eigen::Vector3d q0 = Eigen::Vector3d(1.0, 2.0, -0.5).normalized();
  Eigen::Vector3d v0 = Eigen::Vector3d(0.3, -0.4, 1.1);
  v0 -= v0.dot(q0) * q0;  // tangent
  SphereParticle::State x0;
  x0 << q0, v0;
  RK45 rk45(1e-11, 1e-12);
  const auto trajectory = simulate(particle, x0, constant<3>(Eigen::Vector3d::Zero(), 6.0), rk45, 0.05);
  const double omega = v0.norm();
  double worst_radius = 0, worst_tangency = 0, worst_energy = 0, worst_circle = 0;
  for (std::size_t k = 0; k < trajectory.size(); ++k) {
    const auto& x = trajectory.states()[k];
    const double t = trajectory.times()[k];
    worst_radius = std::max(worst_radius, std::abs(x.head<3>().norm() - 1.0));
    worst_tangency = std::max(worst_tangency, std::abs(x.head<3>().dot(x.tail<3>())));
    worst_energy = std::max(worst_energy, std::abs(particle.energy(x) - particle.energy(x0)));
    // The great circle through q0 in the direction v0 at the constant speed |v0|:
    // q(t) = q0 cos(omega t) + (v0 / omega) sin(omega t) (the plane (13.178) with c = q0 x v0).
    const Eigen::Vector3d expected = q0 * std::cos(omega * t) + v0 / omega * std::sin(omega * t);
    worst_circle = std::max(worst_circle, (x.head<3>() - expected).norm());
  }
  CHECK(worst_radius < 1e-9);
  CHECK(worst_tangency < 1e-9);
  CHECK(worst_energy < 1e-9);
  CHECK(worst_circle < 1e-8);
  // The constraint force -G^T lambda = -2 lambda q is centripetal: lambda = m |q'|^2 / 2.
  CHECK(particle.multiplier(x0, Eigen::Vector3d::Zero()) == Approx(0.5 * 2.0 * v0.squaredNorm()).epsilon(1e-14));
  // G q'' + G' q' = 0 (the twice-differentiated constraint (13.175)).
  const Eigen::Vector3d u(0.7, -1.2, 0.4);
  const SphereParticle::State xdot = particle.f(x0, u);
  CHECK((particle.constraint_jacobian(q0) * xdot.tail<3>())(0) + 2.0 * v0.squaredNorm() == Approx(0.0).margin(1e-13));
  // A force normal to the sphere is absorbed by the constraint.
  CHECK((particle.f(x0, u + 3.0 * q0) - xdot).norm() < 1e-13);
  // Tangential forces: m q'' = u_tangent - m |q'|^2 q.
  const Eigen::Vector3d tangent_force = u - u.dot(q0) * q0;
  CHECK((2.0 * xdot.tail<3>() - (tangent_force - 2.0 * v0.squaredNorm() * q0)).norm() < 1e-13);
}

TEST_CASE("Particle on the sphere under gravity swings like the pendulum (13.65) in a vertical plane",
          "[h3][lagrangian]") {
  const double g = 9.81;
  const SphereParticle particle({1.5, g});
  const systems::Pendulum pendulum({1.0, 1.5, g, 0.0});
  const double theta0 = 1.2, omega0 = -0.4;  // from the downward vertical
  // q = (sin theta, 0, -cos theta), q' = theta' (cos theta, 0, sin theta).
  SphereParticle::State x0;
  x0 << std::sin(theta0), 0.0, -std::cos(theta0), omega0 * std::cos(theta0), 0.0, omega0 * std::sin(theta0);
  const auto sphere_final = advance(rk4, particle, x0, Eigen::Vector3d::Zero(), 2.5, 0.001);
  const auto pendulum_final = advance(rk4, pendulum, Eigen::Vector2d(theta0, omega0), Eigen::Matrix<double, 1, 1>(0.0), 2.5, 0.001);
  const double theta = pendulum_final(0), omega = pendulum_final(1);
  SphereParticle::State expected;
  expected << std::sin(theta), 0.0, -std::cos(theta), omega * std::cos(theta), 0.0, omega * std::sin(theta);
  CHECK((sphere_final - expected).norm() < 1e-9);
  // At rest at the bottom the particle is in equilibrium: gravity is balanced by lambda = m g / 2.
  SphereParticle::State bottom;
  bottom << 0, 0, -1, 0, 0, 0;
  CHECK(particle.f(bottom, Eigen::Vector3d::Zero()).norm() == 0.0);
  CHECK(particle.multiplier(bottom, Eigen::Vector3d::Zero()) == Approx(1.5 * g / 2));
}

TEST_CASE("Lagrangian models reject bad parameters naming them", "[h3][lagrangian][errors]") {
  auto two_link_with = [](auto edit) {
    TwoLinkArmParameters p;
    edit(p);
    return TwoLinkArm(p);
  };
  CHECK_THROWS_WITH(two_link_with([](auto& p) { p.d1 = -1; }), Catch::Contains("TwoLinkArm: d1 must be positive"));
  CHECK_THROWS_WITH(two_link_with([](auto& p) { p.l2 = -0.1; }), Catch::Contains("l2 must be non-negative"));
  CHECK_THROWS_WITH(two_link_with([](auto& p) { p.m1 = 0; }), Catch::Contains("m1 must be positive"));
  CHECK_THROWS_WITH(two_link_with([](auto& p) { p.I2 = std::nan(""); }), Catch::Contains("I2 must be non-negative"));
  CHECK_THROWS_WITH(two_link_with([](auto& p) { p.gravity = -9.81; }), Catch::Contains("gravity must be non-negative"));
  CHECK_THROWS_WITH(two_link_with([](auto& p) { p.max_torque = 0; }), Catch::Contains("max_torque must be positive"));
  CHECK_THROWS_WITH(two_link_with([](auto& p) { p.l1 = 0, p.I1 = 0; }), Catch::Contains("singular"));
  CHECK_THROWS_AS(two_link_with([](auto& p) { p.d1 = 0; }), std::invalid_argument);

  const auto& good = three_link_parameters;
  auto chain_with = [&](auto edit) {
    PlanarArmParameters p = good;
    edit(p);
    return PlanarArm(p);
  };
  CHECK_THROWS_WITH(chain_with([](auto& p) { p.link_lengths[1] = -0.5; }),
                    Catch::Contains("PlanarArm: link_lengths[1] must be positive"));
  CHECK_THROWS_WITH(chain_with([](auto& p) { p.masses[2] = -1; }), Catch::Contains("masses[2] must be positive"));
  CHECK_THROWS_WITH(chain_with([](auto& p) { p.com_distances[0] = -1; }),
                    Catch::Contains("com_distances[0] must be non-negative"));
  CHECK_THROWS_WITH(chain_with([](auto& p) { p.inertias.pop_back(); }),
                    Catch::Contains("inertias has 2 entries, expected 3"));
  CHECK_THROWS_WITH(chain_with([](auto& p) { p.masses.push_back(1.0); }), Catch::Contains("masses has 4 entries"));
  CHECK_THROWS_WITH(chain_with([](auto& p) { p.link_lengths.clear(); }),
                    Catch::Contains("link_lengths must have between 1 and 8 entries, got 0"));
  CHECK_THROWS_WITH(chain_with([](auto& p) { p.link_lengths.assign(9, 1.0); }),
                    Catch::Contains("link_lengths must have between 1 and 8 entries, got 9"));
  CHECK_THROWS_WITH(chain_with([](auto& p) { p.com_distances[1] = 0, p.inertias[1] = 0; }), Catch::Contains("singular"));
  CHECK_THROWS_WITH(SphereParticle({-1.0}), Catch::Contains("SphereParticle: mass must be positive"));
  CHECK_THROWS_WITH(SphereParticle({1.0, -1.0}), Catch::Contains("gravity must be non-negative"));
  CHECK_THROWS_WITH(SphereParticle({1.0, 0.0, -2.0}), Catch::Contains("max_force must be positive"));
}

TEST_CASE("Lagrangian models: surfaces, bounds and simulation by name", "[h3][lagrangian]") {
  const TwoLinkArm bounded({1.0, 0.5, 0.5, 1.0, 1.0, 0.1, 0.1, 9.81, 2.5});
  CHECK(bounded.action_set().upper() == Eigen::Vector2d(2.5, 2.5));
  CHECK(bounded.action_set().lower() == Eigen::Vector2d(-2.5, -2.5));
  CHECK(bounded.topology().is_angle(0));
  CHECK(bounded.topology().is_angle(1));
  CHECK_FALSE(bounded.topology().is_angle(2));
  const PlanarArm arm = chain(4);
  CHECK(arm.state_dim() == 8);
  CHECK(arm.state_names()[5] == "theta2_dot");
  CHECK(std::isinf(arm.action_set().upper()(3)));
  for (int i = 0; i < 8; ++i) CHECK(arm.topology().is_angle(i) == (i < 4));
  // Angles come back wrapped from the simulator; dynamics are 2 pi periodic in them.
  PlanarArm::State x(8), shifted(8);
  x << 0.1, 0.2, 0.3, 0.4, 1, -1, 1, -1;
  shifted = x;
  shifted(2) += 2 * pi;
  CHECK(relative_error(Eigen::VectorXd(arm.f(shifted, PlanarArm::Action::Zero(4))),
                       Eigen::VectorXd(arm.f(x, PlanarArm::Action::Zero(4)))) < 1e-12);
  ActionTrajectoryOf<PlanarArm> actions;
  actions.append(PlanarArm::Action::Zero(4), 0.5);
  const auto trajectory = simulate_named(arm, x, actions, "rk4", 0.01);
  CHECK(trajectory.size() == 51);
  const SphereParticle particle;
  CHECK(particle.state_names() == std::vector<std::string>{"q1", "q2", "q3", "q1_dot", "q2_dot", "q3_dot"});
  CHECK(particle.mass_matrix(Eigen::Vector3d::UnitX()) == 2.0 * Eigen::Matrix3d::Identity());
}
