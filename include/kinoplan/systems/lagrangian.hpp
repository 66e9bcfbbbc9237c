#pragma once
/// \file lagrangian.hpp
/// Mechanical systems from the Euler-Lagrange equation (Section 13.4): the general form
///
///     M(q) q'' + C(q, q') q' + g(q) = u                                            (13.142)
///
/// with the mass matrix M of the kinetic energy K = q'^T M(q) q' / 2 (13.126), the Coriolis
/// matrix C built from the Christoffel symbols (13.146)-(13.147) and the gradient g of the
/// potential energy, converted to the phase space x = (q, q') by (13.148):
///
///     q'' = M(q)^-1 (u - C(q, q') q' - g(q)).
///
/// Models:
/// - `TwoLinkArm`: the two-link manipulator of Example 13.13 in closed form.
/// - `PlanarArm`: a planar open chain of n <= 8 revolute links (Exercise 12 of Chapter 13
///   generalised), M from the link Jacobians and C from analytic derivatives of M.
/// - `SphereParticle`: a particle on the unit sphere through a Lagrange multiplier
///   (Example 13.14, (13.179)-(13.180)).
///
/// Conventions of the arms: gravity acts along -y, absolute link angles are measured from the +x
/// axis, joint angles are relative (theta_i is the angle of link i with respect to link i-1), and
/// the torque u_i acts at joint i.

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "kinoplan/core/action_set.hpp"
#include "kinoplan/core/concepts.hpp"
#include "kinoplan/core/errors.hpp"
#include "kinoplan/core/topology.hpp"
#include "kinoplan/core/trig.hpp"

namespace kinoplan::systems {

namespace lagrangian_detail {

/// Validates max_torque / max_force: positive (infinity allowed: unbounded actions).
inline void validate_action_bound(double bound, std::string_view where, std::string_view name) {
  if (std::isnan(bound) || !(bound > 0.0))
    check::fail(where, std::string(name) + " must be positive, got " + check::format_number(bound));
}

/// A link with neither rotational inertia nor a centre of mass away from its joint would make
/// M(q) singular: q'^T M q' = sum_i m_i |c_i'|^2 + I_i phi_i'^2 vanishes for phi_i' != 0 when
/// I_i = 0 and l_i = 0 (by induction over the chain, I_i + m_i l_i^2 > 0 for every link makes M
/// positive definite).
inline void validate_link_inertia(double inertia, double mass, double com, std::string_view where,
                                  const std::string& index) {
  if (!(inertia + mass * com * com > 0.0))
    check::fail(where, "link " + index + " has zero inertia about its joint (I" + index + " + m" + index +
                           " l" + index + "^2 = 0): the mass matrix would be singular");
}

}  // namespace lagrangian_detail

// ---------------------------------------------------------------------------------------------
// Two-link manipulator
// ---------------------------------------------------------------------------------------------

/// Parameters of Example 13.13 (Figure 13.13).
struct TwoLinkArmParameters {
  double d1 = 1.0;   ///< length of link A1 (joint 1 to joint 2), > 0
  double l1 = 0.5;   ///< distance from joint 1 to the centre of mass of A1, >= 0
  double l2 = 0.5;   ///< distance from joint 2 to the centre of mass of A2, >= 0
  double m1 = 1.0;   ///< mass of A1, > 0
  double m2 = 1.0;   ///< mass of A2, > 0
  double I1 = 0.1;   ///< moment of inertia of A1 about its centre of mass, >= 0
  double I2 = 0.1;   ///< moment of inertia of A2 about its centre of mass, >= 0
  double gravity = 9.81;  ///< g >= 0, along -y
  double max_torque = std::numeric_limits<double>::infinity();  ///< |u_i| <= max_torque
};

/// The two-link manipulator of Example 13.13, x = (theta1, theta2, theta1', theta2'),
/// u = (u1, u2) the joint torques. C = S^1 x S^1; both angles wrap.
///
/// The printed example is wrong past the mass matrix (13.156); this follows the corrected forms
/// (SEED-NOTES, verified against the Euler-Lagrange equation): theta2 is the elbow angle relative
/// to link 1, and with r = m2 d1 l2 sin theta2
///
///     C = -r [[theta2', theta1' + theta2'], [-theta1', 0]]                 (13.159), corrected
///     g1 = g ((m1 l1 + m2 d1) cos theta1 + m2 l2 cos(theta1 + theta2))     (13.158), corrected
///     g2 = g m2 l2 cos(theta1 + theta2)
///
/// so that (13.161), corrected, reads
///
///     m11 theta1'' + m12 theta2'' - 2 r theta1' theta2' - r theta2'^2 + g1 = u1
///     m21 theta1'' + m22 theta2'' + r theta1'^2 + g2 = u2.
class TwoLinkArm {
public:
  using State = Eigen::Vector4d;
  using Action = Eigen::Vector2d;
  using Configuration = Eigen::Vector2d;
  using Matrix = Eigen::Matrix2d;

  explicit TwoLinkArm(const TwoLinkArmParameters& p = {}) : p_(p) {
    constexpr std::string_view where = "TwoLinkArm";
    check::positive(p.d1, where, "d1");
    check::non_negative(p.l1, where, "l1");
    check::non_negative(p.l2, where, "l2");
    check::positive(p.m1, where, "m1");
    check::positive(p.m2, where, "m2");
    check::non_negative(p.I1, where, "I1");
    check::non_negative(p.I2, where, "I2");
    check::non_negative(p.gravity, where, "gravity");
    lagrangian_detail::validate_action_bound(p.max_torque, where, "max_torque");
    lagrangian_detail::validate_link_inertia(p.I1, p.m1, p.l1, where, "1");
    lagrangian_detail::validate_link_inertia(p.I2, p.m2, p.l2, where, "2");
    topology_ = Topology(4);
    topology_.set_angle(0).set_angle(1);
    actions_ = ActionSet<2>(Action::Constant(-p.max_torque), Action::Constant(p.max_torque));
  }

  const TwoLinkArmParameters& parameters() const { return p_; }
  int state_dim() const { return 4; }
  int action_dim() const { return 2; }
  const Topology& topology() const { return topology_; }
  const ActionSet<2>& action_set() const { return actions_; }

  /// M(q) of (13.155)-(13.156).
  Matrix mass_matrix(const Configuration& q) const {
    const double c2 = math::cos(q(1));
    Matrix m;
    m(0, 0) = m11_constant_ + 2.0 * m2_d1_l2_ * c2;
    m(0, 1) = m(1, 0) = m22_ + m2_d1_l2_ * c2;
    m(1, 1) = m22_;
    return m;
  }

  /// dM/dtheta2 (M does not depend on theta1): dm11 = -2 m2 d1 l2 sin theta2, dm12 = dm21 =
  /// -m2 d1 l2 sin theta2, dm22 = 0.
  Matrix mass_matrix_derivative(const Configuration& q, int coordinate) const {
    if (coordinate < 0 || coordinate > 1)
      check::fail("TwoLinkArm::mass_matrix_derivative", "coordinate must be 0 or 1, got " + std::to_string(coordinate));
    Matrix d = Matrix::Zero();
    if (coordinate == 1) {
      const double r = m2_d1_l2_ * math::sin(q(1));
      d << -2.0 * r, -r, -r, 0.0;
    }
    return d;
  }

  /// C(q, q') of (13.159), corrected; C q' is the Coriolis and centrifugal term of (13.142).
  Matrix coriolis(const Configuration& q, const Configuration& qdot) const {
    const double r = m2_d1_l2_ * math::sin(q(1));
    Matrix c;
    c << -r * qdot(1), -r * (qdot(0) + qdot(1)), r * qdot(0), 0.0;
    return c;
  }

  /// g(q) = dV/dq of (13.158), corrected.
  Configuration gravity(const Configuration& q) const {
    const double c1 = math::cos(q(0)), c12 = math::cos(q(0) + q(1));
    const double g2 = gravity_m2_l2_ * c12;
    return {gravity_first_ * c1 + g2, g2};
  }

  /// (13.148): x' = (q', M^-1 (u - C q' - g)), with M^-1 of the 2 x 2 matrix in closed form.
  State f(const State& x, const Action& u) const {
    const Terms t = terms(x(0), x(1), x(2), x(3));
    const double b1 = u(0) - t.bias1, b2 = u(1) - t.bias2;
    const double inverse_det = 1.0 / (t.m11 * m22_ - t.m12 * t.m12);
    return {x(2), x(3), (m22_ * b1 - t.m12 * b2) * inverse_det, (t.m11 * b2 - t.m12 * b1) * inverse_det};
  }

  Configuration configuration(const State& x) const { return x.head<2>(); }

  /// Inverse dynamics: the torques u = M(q) q'' + C(q, q') q' + g(q) of (13.142) that give the
  /// acceleration q'' at (q, q'); (13.161), corrected. The map from u to q'' at a fixed (q, q')
  /// is affine, so the accelerations the torque box allows, U'(q, q') of (14.24), form a
  /// parallelogram (Figure 14.15a).
  Action inverse_dynamics(const Configuration& q, const Configuration& qdot, const Configuration& qddot) const {
    const Terms t = terms(q(0), q(1), qdot(0), qdot(1));
    return {t.m11 * qddot(0) + t.m12 * qddot(1) + t.bias1, t.m12 * qddot(0) + m22_ * qddot(1) + t.bias2};
  }

  /// A bound on |du_i/dt| along the arc of constant acceleration a = qddot from the speeds
  /// w(0) = qdot_start to w(T) = qdot_end (q' = w(t), w' = a): the safety margin of Figure 14.15b
  /// per unit time. Each of w_1, w_2, w_1 + w_2 is affine in t, so its largest magnitude is at an
  /// end. With B = m2 d1 l2, G1 = g (m1 l1 + m2 d1), G2 = g m2 l2, differentiating
  /// inverse_dynamics along the arc (dm11/dt = -2 B sin theta2 w2, dm12/dt = -B sin theta2 w2,
  /// dr/dt = B cos theta2 w2, m22 constant) and bounding |sin|, |cos| by 1:
  ///
  ///     |du_1/dt| <= B (|w2| (4 |a1| + 3 |a2|) + 2 |w1| |a2| + w2^2 (2 |w1| + |w2|)) + G1 |w1| + G2 |w1 + w2|
  ///     |du_2/dt| <= B (|w2| |a1| + |w2| w1^2 + 2 |w1| |a1|) + G2 |w1 + w2|
  Action torque_rate_bound(const Configuration& qdot_start, const Configuration& qdot_end,
                           const Configuration& qddot) const {
    const double w1 = std::max(std::abs(qdot_start(0)), std::abs(qdot_end(0)));
    const double w2 = std::max(std::abs(qdot_start(1)), std::abs(qdot_end(1)));
    const double w12 = std::max(std::abs(qdot_start(0) + qdot_start(1)), std::abs(qdot_end(0) + qdot_end(1)));
    const double a1 = std::abs(qddot(0)), a2 = std::abs(qddot(1));
    const double b = m2_d1_l2_;
    return {b * (w2 * (4.0 * a1 + 3.0 * a2) + 2.0 * w1 * a2 + w2 * w2 * (2.0 * w1 + w2)) + gravity_first_ * w1 +
                gravity_m2_l2_ * w12,
            b * (w2 * a1 + w2 * w1 * w1 + 2.0 * w1 * a1) + gravity_m2_l2_ * w12};
  }

  /// Kinetic energy q'^T M q' / 2 (13.126).
  double kinetic_energy(const State& x) const {
    const Configuration qdot = x.tail<2>();
    return 0.5 * qdot.dot(mass_matrix(x.head<2>()) * qdot);
  }

  /// Potential energy V = g ((m1 l1 + m2 d1) sin theta1 + m2 l2 sin(theta1 + theta2)), the sum of
  /// (13.150) and (13.153) with theta2 relative.
  double potential_energy(const State& x) const {
    return gravity_first_ * std::sin(x(0)) + gravity_m2_l2_ * std::sin(x(0) + x(1));
  }

  /// Total energy K + V, conserved when u = 0; dE/dt = q' . u otherwise.
  double energy(const State& x) const { return kinetic_energy(x) + potential_energy(x); }

  std::vector<std::string> state_names() const { return {"theta1", "theta2", "theta1_dot", "theta2_dot"}; }
  std::vector<std::string> action_names() const { return {"u1", "u2"}; }

private:
  // The state-dependent parts of (13.161), corrected: m11, m12 (m22 is constant) and the bias
  // C(q, q') q' + g(q) = (-2 r w1 w2 - r w2^2 + g1, r w1^2 + g2), r = m2 d1 l2 sin theta2.
  struct Terms {
    double m11, m12, bias1, bias2;
  };
  Terms terms(double theta1, double theta2, double w1, double w2) const {
    double s2, c2;
    math::sincos(theta2, s2, c2);
    const double c1 = math::cos(theta1), c12 = math::cos(theta1 + theta2);
    const double r = m2_d1_l2_ * s2;
    const double g2 = gravity_m2_l2_ * c12;
    return {m11_constant_ + 2.0 * m2_d1_l2_ * c2, m22_ + m2_d1_l2_ * c2,
            gravity_first_ * c1 + g2 - r * (2.0 * w1 * w2 + w2 * w2), r * w1 * w1 + g2};
  }

  TwoLinkArmParameters p_;
  // Constant parts of (13.156) and (13.158).
  double m22_ = p_.I2 + p_.m2 * p_.l2 * p_.l2;
  double m11_constant_ = p_.I1 + p_.m1 * p_.l1 * p_.l1 + p_.I2 + p_.m2 * (p_.d1 * p_.d1 + p_.l2 * p_.l2);
  double m2_d1_l2_ = p_.m2 * p_.d1 * p_.l2;
  double gravity_first_ = p_.gravity * (p_.m1 * p_.l1 + p_.m2 * p_.d1);
  double gravity_m2_l2_ = p_.gravity * p_.m2 * p_.l2;
  Topology topology_;
  ActionSet<2> actions_;
};

// ---------------------------------------------------------------------------------------------
// Planar open chain of n revolute links
// ---------------------------------------------------------------------------------------------

/// Parameters of a planar arm of n = link_lengths.size() links (1 <= n <= PlanarArm::max_links).
/// Entry i of each list describes link i (from the base).
struct PlanarArmParameters {
  std::vector<double> link_lengths;   ///< a_i > 0: joint i to joint i+1 (the last one: to the tip)
  std::vector<double> com_distances;  ///< l_i >= 0: joint i to the centre of mass of link i
  std::vector<double> masses;         ///< m_i > 0
  std::vector<double> inertias;       ///< I_i >= 0, about the centre of mass
  double gravity = 9.81;              ///< g >= 0, along -y
  double max_torque = std::numeric_limits<double>::infinity();  ///< |u_i| <= max_torque
};

/// A planar open chain of n revolute joints with relative joint angles, x = (q, q') with
/// q = (theta_1, ..., theta_n), u = joint torques. For n = 2 with link_lengths = (d1, .),
/// com_distances = (l1, l2) it is the `TwoLinkArm` of Example 13.13.
///
/// Kinematics: link i has absolute angle phi_i = theta_1 + ... + theta_i; joint i sits at
/// P_i = sum_{j<i} a_j e(phi_j), the centre of mass of link i at c_i = P_i + l_i e(phi_i), with
/// e(phi) = (cos phi, sin phi). Writing d_i(k) = c_i - P_k for k <= i (and 0 for k > i), and J the
/// rotation by +90 degrees, the link Jacobians are
///
///     Jv_i = dc_i/dq = [J d_i(1), ..., J d_i(n)]  (2 x n),   Jw_i = dphi_i/dq = [1 .. 1 0 .. 0],
///
/// and M(q) = sum_i m_i Jv_i^T Jv_i + I_i Jw_i^T Jw_i. Since d d_i(k) / dq_p = J d_i(max(k, p)),
/// the derivatives of M are, with a x b = a_x b_y - a_y b_x,
///
///     dm_kl/dq_p = sum_i m_i (d_i(max(k,p)) x d_i(l) + d_i(max(l,p)) x d_i(k))
///
/// (the inertia terms are constant). C follows from the Christoffel symbols (13.146)-(13.147),
/// and g_k = dV/dq_k = g sum_{i>=k} m_i d_i(k)_x from V = g sum_i m_i c_i,y.
///
/// All vectors and matrices use bounded storage (at most `max_links` links), so f allocates
/// nothing.
class PlanarArm {
public:
  static constexpr int max_links = 8;
  using State = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, 2 * max_links, 1>;
  using Action = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, max_links, 1>;
  using Configuration = Action;
  using Matrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, max_links, max_links>;
  using Jacobian = Eigen::Matrix<double, 2, Eigen::Dynamic, Eigen::ColMajor, 2, max_links>;

  explicit PlanarArm(const PlanarArmParameters& p) : p_(p) {
    constexpr std::string_view where = "PlanarArm";
    const std::size_t n = p.link_lengths.size();
    if (n < 1 || n > static_cast<std::size_t>(max_links))
      check::fail(where, "link_lengths must have between 1 and " + std::to_string(max_links) +
                             " entries, got " + std::to_string(n));
    auto same_size = [&](const std::vector<double>& list, std::string_view name) {
      if (list.size() != n)
        check::fail(where, std::string(name) + " has " + std::to_string(list.size()) + " entries, expected " +
                               std::to_string(n) + " (one per link, as link_lengths)");
    };
    same_size(p.com_distances, "com_distances");
    same_size(p.masses, "masses");
    same_size(p.inertias, "inertias");
    for (std::size_t i = 0; i < n; ++i) {
      // Appended rather than "[" + to_string(i): GCC 12 warns falsely (-Wrestrict, PR 105329) on
      // the operator+(const char*, string&&) form once inlined.
      std::string index("[");
      index += std::to_string(i);
      index += ']';
      check::positive(p.link_lengths[i], where, "link_lengths" + index);
      check::non_negative(p.com_distances[i], where, "com_distances" + index);
      check::positive(p.masses[i], where, "masses" + index);
      check::non_negative(p.inertias[i], where, "inertias" + index);
      if (!(p.inertias[i] + p.masses[i] * p.com_distances[i] * p.com_distances[i] > 0.0))
        check::fail(where, "link " + std::to_string(i) +
                               " has inertias[i] + masses[i] com_distances[i]^2 = 0: the mass matrix "
                               "would be singular");
    }
    check::non_negative(p.gravity, where, "gravity");
    lagrangian_detail::validate_action_bound(p.max_torque, where, "max_torque");
    n_ = static_cast<int>(n);
    topology_ = Topology(2 * n_);
    for (int i = 0; i < n_; ++i) topology_.set_angle(i);
    Eigen::VectorXd bound = Eigen::VectorXd::Constant(n_, p.max_torque);
    actions_ = ActionSet<Eigen::Dynamic>(-bound, bound);
  }

  const PlanarArmParameters& parameters() const { return p_; }
  int links() const { return n_; }
  int state_dim() const { return 2 * n_; }
  int action_dim() const { return n_; }
  const Topology& topology() const { return topology_; }
  const ActionSet<Eigen::Dynamic>& action_set() const { return actions_; }

  /// Centre of mass c_i of link i (0-based) in the plane.
  Eigen::Vector2d center_of_mass(const Configuration& q, int link) const {
    check_link(link, "PlanarArm::center_of_mass");
    check::dimension(q.size(), n_, "PlanarArm::center_of_mass", "q");
    const Kinematics k = kinematics(q);
    return k.com[static_cast<std::size_t>(link)];
  }

  /// Jv_i = dc_i/dq, the 2 x n Jacobian of the centre of mass of link i (0-based).
  Jacobian com_jacobian(const Configuration& q, int link) const {
    check_link(link, "PlanarArm::com_jacobian");
    check::dimension(q.size(), n_, "PlanarArm::com_jacobian", "q");
    return com_jacobian(kinematics(q), link);
  }

  /// M(q) = sum_i m_i Jv_i^T Jv_i + I_i Jw_i^T Jw_i.
  Matrix mass_matrix(const Configuration& q) const { return mass_matrix(kinematics(q)); }

  /// dM/dq_p (0-based p), analytic (see the class comment).
  Matrix mass_matrix_derivative(const Configuration& q, int coordinate) const {
    check_link(coordinate, "PlanarArm::mass_matrix_derivative");
    const Kinematics k = kinematics(q);
    const Crosses x = crosses(k);
    return mass_matrix_partial(x, coordinate);
  }

  /// C(q, q') with c_ij = sum_k c_ijk q'_k (13.146) and the Christoffel symbols
  /// c_ijk = (dm_ij/dq_k + dm_ik/dq_j - dm_jk/dq_i) / 2 (13.147).
  Matrix coriolis(const Configuration& q, const Configuration& qdot) const {
    const Kinematics k = kinematics(q);
    return coriolis(crosses(k), qdot);
  }

  /// g(q) = dV/dq with V = g sum_i m_i c_i,y.
  Configuration gravity(const Configuration& q) const { return gravity(kinematics(q)); }

  /// (13.148): x' = (q', M^-1 (u - C q' - g)), M solved by a Cholesky factorisation (M is
  /// symmetric positive definite).
  ///
  /// The vector C(q, q') q' is the same for every Coriolis matrix satisfying (13.143), so f
  /// evaluates it in O(n^2) rather than through the O(n^3) Christoffel sums of `coriolis`: from
  /// d/dt dK/dq' - dK/dq = M q'' + sum_i m_i Jv_i^T Jv_i' q' (the inertia terms drop out because
  /// Jw_i is constant),
  ///
  ///     (C q')_k = sum_{i>=k} m_i (J d_i(k)) . a_i = sum_{i>=k} m_i d_i(k) x a_i,
  ///     a_i = Jv_i' q' = -sum_{j<=i} s_ij phi_j'^2 e(phi_j),
  ///
  /// the centripetal acceleration of c_i at q'' = 0 (s_ij = a_j for j < i, s_ii = l_i). The tests
  /// check it against coriolis(q, q') q'.
  State f(const State& x, const Action& u) const {
    const int n = n_;
    const Configuration q = x.head(n), qdot = x.tail(n);
    const Kinematics k = kinematics(q);
    const Matrix m = mass_matrix(k);
    Configuration rhs = u - gravity(k);
    // a_i accumulated link by link: joint_acceleration is the velocity-product acceleration of
    // joint i, -sum_{j<i} a_j phi_j'^2 e(phi_j).
    Eigen::Vector2d joint_acceleration(0.0, 0.0);
    double phidot = 0.0;
    for (int i = 0; i < n; ++i) {
      const auto s = static_cast<std::size_t>(i);
      phidot += qdot(i);
      const double squared_rate = phidot * phidot;
      const Eigen::Vector2d e = k.unit[s];
      const Eigen::Vector2d a = joint_acceleration - (p_.com_distances[s] * squared_rate) * e;
      joint_acceleration -= (p_.link_lengths[s] * squared_rate) * e;
      const double mass = p_.masses[s];
      for (int kk = 0; kk <= i; ++kk) {
        const Eigen::Vector2d d = k.d(i, kk);
        rhs(kk) -= mass * (d.x() * a.y() - d.y() * a.x());
      }
    }
    State xdot(2 * n);
    xdot.head(n) = qdot;
    xdot.tail(n) = solve_spd(m, rhs);
    return xdot;
  }

  Configuration configuration(const State& x) const { return x.head(n_); }

  /// Kinetic energy q'^T M q' / 2 (13.126).
  double kinetic_energy(const State& x) const {
    const Configuration qdot = x.tail(n_);
    return 0.5 * qdot.dot(mass_matrix(Configuration(x.head(n_))) * qdot);
  }

  /// Potential energy V = g sum_i m_i c_i,y.
  double potential_energy(const State& x) const {
    const Kinematics k = kinematics(Configuration(x.head(n_)));
    double v = 0.0;
    for (int i = 0; i < n_; ++i) v += p_.masses[static_cast<std::size_t>(i)] * k.com[static_cast<std::size_t>(i)].y();
    return p_.gravity * v;
  }

  /// Total energy K + V, conserved when u = 0.
  double energy(const State& x) const { return kinetic_energy(x) + potential_energy(x); }

  std::vector<std::string> state_names() const {
    std::vector<std::string> names;
    for (int i = 1; i <= n_; ++i) names.push_back("theta" + std::to_string(i));
    for (int i = 1; i <= n_; ++i) names.push_back("theta" + std::to_string(i) + "_dot");
    return names;
  }
  std::vector<std::string> action_names() const {
    std::vector<std::string> names;
    for (int i = 1; i <= n_; ++i) names.push_back("u" + std::to_string(i));
    return names;
  }

private:
  // Positions of one configuration: joints P_k and centres of mass c_i.
  struct Kinematics {
    std::array<Eigen::Vector2d, max_links> joint;
    std::array<Eigen::Vector2d, max_links> com;
    std::array<Eigen::Vector2d, max_links> unit;  // e(phi_i)
    int n;
    // d_i(k) = c_i - P_k for k <= i, zero beyond (d d_i(k)/dq_p = J d_i(max(k, p)) uses it).
    Eigen::Vector2d d(int i, int k) const {
      return k <= i ? Eigen::Vector2d(com[static_cast<std::size_t>(i)] - joint[static_cast<std::size_t>(k)])
                    : Eigen::Vector2d::Zero();
    }
  };

  // m_i (d_i(a) x d_i(b)) summed over the links i >= i0, for every a, b: the building block of
  // dM/dq. cross[i0][a][b] = sum_{i >= i0} m_i d_i(a) x d_i(b).
  struct Crosses {
    std::array<std::array<std::array<double, max_links>, max_links>, max_links> suffix{};
    int n;
  };

  void check_link(int link, std::string_view where) const {
    if (link < 0 || link >= n_)
      check::fail(where, "index " + std::to_string(link) + " out of range [0, " + std::to_string(n_) + ")");
  }

  Kinematics kinematics(const Configuration& q) const {
    Kinematics k;
    k.n = n_;
    double phi = 0.0;
    Eigen::Vector2d joint(0.0, 0.0);
    for (int i = 0; i < n_; ++i) {
      const auto s = static_cast<std::size_t>(i);
      phi += q(i);
      double sin_phi, cos_phi;
      math::sincos(phi, sin_phi, cos_phi);
      const Eigen::Vector2d e(cos_phi, sin_phi);
      k.joint[s] = joint;
      k.unit[s] = e;
      k.com[s] = joint + p_.com_distances[s] * e;
      joint += p_.link_lengths[s] * e;
    }
    return k;
  }

  Jacobian com_jacobian(const Kinematics& k, int link) const {
    Jacobian jv = Jacobian::Zero(2, n_);
    for (int col = 0; col <= link; ++col) {
      const Eigen::Vector2d d = k.d(link, col);
      jv(0, col) = -d.y();  // J d: rotation by +90 degrees
      jv(1, col) = d.x();
    }
    return jv;
  }

  Matrix mass_matrix(const Kinematics& k) const {
    Matrix m = Matrix::Zero(n_, n_);
    std::array<Eigen::Vector2d, max_links> d;
    for (int i = 0; i < n_; ++i) {
      const auto s = static_cast<std::size_t>(i);
      // m_i Jv_i^T Jv_i, written out: column a of Jv_i is J d_i(a) (zero beyond i), and J is a
      // rotation, so the (a, b) entry is m_i d_i(a) . d_i(b). Jw_i has ones in columns 0..i, so
      // I_i Jw_i^T Jw_i adds I_i to the leading (i+1) x (i+1) block. Lower triangle, mirrored.
      for (int a = 0; a <= i; ++a) d[static_cast<std::size_t>(a)] = k.d(i, a);
      for (int a = 0; a <= i; ++a)
        for (int b = 0; b <= a; ++b)
          m(a, b) += p_.masses[s] * d[static_cast<std::size_t>(a)].dot(d[static_cast<std::size_t>(b)]) + p_.inertias[s];
    }
    for (int a = 0; a < n_; ++a)
      for (int b = a + 1; b < n_; ++b) m(a, b) = m(b, a);
    return m;
  }

  Crosses crosses(const Kinematics& k) const {
    Crosses x;
    x.n = n_;
    for (int i = n_ - 1; i >= 0; --i) {
      const double mass = p_.masses[static_cast<std::size_t>(i)];
      for (int a = 0; a < n_; ++a)
        for (int b = 0; b < n_; ++b) {
          const Eigen::Vector2d da = k.d(i, a), db = k.d(i, b);
          const double term = mass * (da.x() * db.y() - da.y() * db.x());
          const double rest = i + 1 < n_ ? x.suffix[static_cast<std::size_t>(i + 1)][static_cast<std::size_t>(a)]
                                                   [static_cast<std::size_t>(b)]
                                         : 0.0;
          x.suffix[static_cast<std::size_t>(i)][static_cast<std::size_t>(a)][static_cast<std::size_t>(b)] = term + rest;
        }
    }
    return x;
  }

  // dm_kl/dq_p = sum_{i >= max(k,l,p)} m_i (d_i(max(k,p)) x d_i(l) + d_i(max(l,p)) x d_i(k)); the
  // terms with i < max(k, l, p) vanish because d_i(j) = 0 for j > i.
  static double mass_partial(const Crosses& x, int k, int l, int p) {
    const int first = std::max(std::max(k, l), p);
    const auto& s = x.suffix[static_cast<std::size_t>(first)];
    return s[static_cast<std::size_t>(std::max(k, p))][static_cast<std::size_t>(l)] +
           s[static_cast<std::size_t>(std::max(l, p))][static_cast<std::size_t>(k)];
  }

  Matrix mass_matrix_partial(const Crosses& x, int p) const {
    Matrix d(n_, n_);
    for (int k = 0; k < n_; ++k)
      for (int l = 0; l < n_; ++l) d(k, l) = mass_partial(x, k, l, p);
    return d;
  }

  Matrix coriolis(const Crosses& x, const Configuration& qdot) const {
    Matrix c = Matrix::Zero(n_, n_);
    for (int i = 0; i < n_; ++i)
      for (int j = 0; j < n_; ++j) {
        double sum = 0.0;
        for (int k = 0; k < n_; ++k)
          sum += 0.5 * (mass_partial(x, i, j, k) + mass_partial(x, i, k, j) - mass_partial(x, j, k, i)) * qdot(k);
        c(i, j) = sum;
      }
    return c;
  }

  Configuration gravity(const Kinematics& k) const {
    Configuration g = Configuration::Zero(n_);
    for (int kk = 0; kk < n_; ++kk) {
      double sum = 0.0;
      for (int i = kk; i < n_; ++i) sum += p_.masses[static_cast<std::size_t>(i)] * k.d(i, kk).x();
      g(kk) = p_.gravity * sum;
    }
    return g;
  }

  // Solves M z = b for symmetric positive definite M by an in-place Cholesky factorisation
  // M = L L^T on bounded storage (Eigen's LLT would do the same; this keeps the storage explicit).
  Configuration solve_spd(Matrix m, Configuration b) const {
    const int n = n_;
    for (int j = 0; j < n; ++j) {
      double diagonal = m(j, j);
      for (int k = 0; k < j; ++k) diagonal -= m(j, k) * m(j, k);
      const double root = std::sqrt(diagonal);
      m(j, j) = root;
      for (int i = j + 1; i < n; ++i) {
        double sum = m(i, j);
        for (int k = 0; k < j; ++k) sum -= m(i, k) * m(j, k);
        m(i, j) = sum / root;
      }
    }
    for (int i = 0; i < n; ++i) {  // L y = b
      for (int k = 0; k < i; ++k) b(i) -= m(i, k) * b(k);
      b(i) /= m(i, i);
    }
    for (int i = n - 1; i >= 0; --i) {  // L^T z = y
      for (int k = i + 1; k < n; ++k) b(i) -= m(k, i) * b(k);
      b(i) /= m(i, i);
    }
    return b;
  }

  PlanarArmParameters p_;
  int n_ = 0;
  Topology topology_;
  ActionSet<Eigen::Dynamic> actions_;
};

// ---------------------------------------------------------------------------------------------
// Particle on the unit sphere
// ---------------------------------------------------------------------------------------------

struct SphereParticleParameters {
  double mass = 2.0;      ///< m > 0 (Example 13.14 takes m = 2)
  double gravity = 0.0;   ///< g >= 0 along -q3; 0 as in Example 13.14 ("without friction or gravity")
  double max_force = std::numeric_limits<double>::infinity();  ///< |u_i| <= max_force
};

/// A particle on the unit sphere (Example 13.14), x = (q, q') in R^6, u a force in R^3, through
/// the constrained Lagrangian (13.179)-(13.180):
///
///     M q'' + C q' + g(q) + G(q)^T lambda = u,    M = m I, C = 0, g = (0, 0, m g),
///
/// with the Pfaffian form (13.176) of the constraint (13.175): G(q) = 2 q^T (1 x 3).
/// (13.179)-(13.180), corrected: G is k x n (here 1 x 3), and lambda follows from the constraint
/// differentiated twice, G q'' + G' q' = 0 (G' q' = 2 q' . q'), which gives
///
///     lambda = (G M^-1 G^T)^-1 (G M^-1 (u - C q' - g) + G' q')
///            = (q . w + m |q'|^2) / (2 |q|^2),   w = u - g(q).
///
/// Sign convention: lambda enters (13.179) with a plus sign, so the constraint force is
/// -G^T lambda = -2 lambda q; for free motion lambda = m |q'|^2 / 2 > 0 and the force is the
/// centripetal -m |q'|^2 q. (The book's (13.177) uses the opposite sign of lambda, which the text
/// notes is immaterial.) Hence
///
///     q'' = (w - q (q . w + m |q'|^2) / |q|^2) / m.
///
/// With the |q|^2 kept in the denominator, d/dt (q . q') = |q'|^2 + q . q'' = 0 holds for every q,
/// so q . q' and |q|^2 are exact first integrals of this ODE: a state that starts on the sphere
/// with a tangent velocity stays there up to the integrator's error, without stabilisation.
class SphereParticle {
public:
  using State = Eigen::Matrix<double, 6, 1>;
  using Action = Eigen::Vector3d;
  using Configuration = Eigen::Vector3d;

  explicit SphereParticle(const SphereParticleParameters& p = {}) : p_(p) {
    check::positive(p.mass, "SphereParticle", "mass");
    check::non_negative(p.gravity, "SphereParticle", "gravity");
    lagrangian_detail::validate_action_bound(p.max_force, "SphereParticle", "max_force");
    topology_ = Topology(6);
    actions_ = ActionSet<3>(Action::Constant(-p.max_force), Action::Constant(p.max_force));
  }

  const SphereParticleParameters& parameters() const { return p_; }
  int state_dim() const { return 6; }
  int action_dim() const { return 3; }
  const Topology& topology() const { return topology_; }
  const ActionSet<3>& action_set() const { return actions_; }

  /// M = m I.
  Eigen::Matrix3d mass_matrix(const Configuration&) const { return p_.mass * Eigen::Matrix3d::Identity(); }
  /// C = 0 (M is constant).
  Eigen::Matrix3d coriolis(const Configuration&, const Configuration&) const { return Eigen::Matrix3d::Zero(); }
  /// g(q) = dV/dq = (0, 0, m g) for V = m g q3.
  Configuration gravity(const Configuration&) const { return {0.0, 0.0, p_.mass * p_.gravity}; }
  /// G(q) = 2 q^T, the Pfaffian coefficients of (13.176).
  Eigen::RowVector3d constraint_jacobian(const Configuration& q) const { return 2.0 * q.transpose(); }

  /// The Lagrange multiplier lambda of (13.180), corrected (see the class comment).
  double multiplier(const State& x, const Action& u) const {
    const Configuration q = x.head<3>(), qdot = x.tail<3>();
    const Configuration w = u - gravity(q);
    return (q.dot(w) + p_.mass * qdot.squaredNorm()) / (2.0 * q.squaredNorm());
  }

  /// x' = (q', (u - g - G^T lambda) / m).
  State f(const State& x, const Action& u) const {
    const Configuration q = x.head<3>(), qdot = x.tail<3>();
    const Configuration w(u(0), u(1), u(2) - p_.mass * p_.gravity);
    const double scale = (q.dot(w) + p_.mass * qdot.squaredNorm()) / q.squaredNorm();
    State xdot;
    xdot.head<3>() = qdot;
    xdot.tail<3>() = (w - scale * q) * inverse_mass_;
    return xdot;
  }

  Configuration configuration(const State& x) const { return x.head<3>(); }

  /// Energy m |q'|^2 / 2 + m g q3, conserved when u = 0 (the constraint force does no work:
  /// q' . G^T lambda = 2 lambda q . q' = 0).
  double energy(const State& x) const {
    return 0.5 * p_.mass * x.tail<3>().squaredNorm() + p_.mass * p_.gravity * x(2);
  }

  std::vector<std::string> state_names() const { return {"q1", "q2", "q3", "q1_dot", "q2_dot", "q3_dot"}; }
  std::vector<std::string> action_names() const { return {"u1", "u2", "u3"}; }

private:
  SphereParticleParameters p_;
  double inverse_mass_ = 1.0 / p_.mass;
  Topology topology_;
  ActionSet<3> actions_;
};

static_assert(System<TwoLinkArm> && System<PlanarArm> && System<SphereParticle>);

}  // namespace kinoplan::systems
