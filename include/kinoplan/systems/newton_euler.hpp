#pragma once
/// \file newton_euler.hpp
/// The Newton-Euler models of Section 13.3: the lunar lander (Example 13.7), the planar rigid
/// body (13.109), the free-floating 3-D rigid body with thrusters (13.105, with the quaternion
/// rates (13.103) corrected; the spacecraft of Implementation 16) and the car with tire skidding
/// (13.111)-(13.113).
///
/// Every model is a `System` (core/concepts.hpp): fixed-size states, `f(x, u)` free of heap
/// allocation, parameters validated by the constructor with messages that name the parameter.

#include <Eigen/Core>
#include <Eigen/Geometry>  // cross products
#include <Eigen/LU>        // 3x3 determinant and inverse of the inertia matrix
#include <cmath>
#include <limits>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "kinoplan/core/action_set.hpp"
#include "kinoplan/core/attributes.hpp"
#include "kinoplan/core/errors.hpp"
#include "kinoplan/core/topology.hpp"
#include "kinoplan/core/trig.hpp"

namespace kinoplan::systems {

namespace detail {
// "positive, or +infinity" for action bounds: an unbounded action is allowed, NaN and zero are not.
inline void positive_bound(double value, std::string_view where, std::string_view name) {
  if (std::isnan(value) || !(value > 0.0))
    check::fail(where, std::string(name) + " must be positive, got " + check::format_number(value));
}
}  // namespace detail

// ---------------------------------------------------------------------------------------------
// Lunar lander
// ---------------------------------------------------------------------------------------------

/// Parameters of the lunar lander (Example 13.7). Forces in newtons, mass in kg.
struct LunarLanderParameters {
  double mass = 1.0;      ///< m > 0
  double f_left = 1.0;    ///< f_l > 0, force of the left thruster (it pushes the lander to the right, +q1)
  double f_right = 1.0;   ///< f_r > 0, force of the right thruster (it pushes to the left, -q1)
  double f_up = 3.0;      ///< f_u > 0, force of the bottom thruster (it pushes up, +q2)
  double gravity = 1.622; ///< g >= 0, lunar gravity in m/s^2, acting along -q2
};

/// The lunar lander of Example 13.7: a particle in the plane with three binary thrusters,
/// x = (q1, q2, q1', q2') with q1 horizontal and q2 vertical (up), u = (u_l, u_r, u_u) in {0, 1}^3:
///
///     q1' = x3,   x3' = (u_l f_l - u_r f_r) / m                                       (13.58)
///     q2' = x4,   x4' = u_u f_u / m - g                                                (13.59)
///
/// (13.60) as printed carries a stray factor f_s / m on x3'; (13.58)-(13.59), from Newton's law
/// (13.56)-(13.57), are implemented. U is finite with |U| = 8 (`action_set().is_finite()`), so an
/// action with a component other than 0 or 1 lies outside U. The model is affine, not linear
/// (gravity is a constant term), so it deliberately has no A()/B() and the "exact" integrator
/// does not apply.
class LunarLander {
public:
  using State = Eigen::Vector4d;
  using Action = Eigen::Vector3d;
  using Configuration = Eigen::Vector2d;
  using StateJacobian = Eigen::Matrix4d;
  using ActionJacobian = Eigen::Matrix<double, 4, 3>;

  explicit LunarLander(const LunarLanderParameters& p = {}) : p_(p) {
    check::positive(p.mass, "LunarLander", "mass");
    check::positive(p.f_left, "LunarLander", "f_left");
    check::positive(p.f_right, "LunarLander", "f_right");
    check::positive(p.f_up, "LunarLander", "f_up");
    check::non_negative(p.gravity, "LunarLander", "gravity");
    left_gain_ = p.f_left / p.mass;
    right_gain_ = p.f_right / p.mass;
    up_gain_ = p.f_up / p.mass;
    topology_ = Topology(4);
    actions_ = ActionSet<3>(Action::Zero(), Action::Ones());
    std::vector<Action> all;
    for (int k = 0; k < 8; ++k) all.emplace_back(k & 1, (k >> 1) & 1, (k >> 2) & 1);
    actions_.set_discrete(std::move(all), /*whole_set=*/true);
  }

  const LunarLanderParameters& parameters() const { return p_; }
  int state_dim() const { return 4; }
  int action_dim() const { return 3; }
  const Topology& topology() const { return topology_; }
  const ActionSet<3>& action_set() const { return actions_; }

  /// (13.58)-(13.59) with x1' = x3, x2' = x4.
  State f(const State& x, const Action& u) const {
    return {x(2), x(3), left_gain_ * u(0) - right_gain_ * u(1), up_gain_ * u(2) - p_.gravity};
  }

  /// df/dx: constant (the double integrator's shift).
  StateJacobian jacobian_x(const State&, const Action&) const {
    StateJacobian a = StateJacobian::Zero();
    a(0, 2) = a(1, 3) = 1.0;
    return a;
  }
  /// df/du: constant, the thruster forces over the mass with their signs.
  ActionJacobian jacobian_u(const State&, const Action&) const {
    ActionJacobian b = ActionJacobian::Zero();
    b(2, 0) = left_gain_;
    b(2, 1) = -right_gain_;
    b(3, 2) = up_gain_;
    return b;
  }

  /// kappa(x) = (q1, q2): the lander does not rotate, C = R^2.
  Configuration configuration(const State& x) const { return x.head<2>(); }

  /// Mechanical energy m (x3^2 + x4^2) / 2 + m g q2; its rate is the thrusters' power.
  double energy(const State& x) const {
    return 0.5 * p_.mass * (x(2) * x(2) + x(3) * x(3)) + p_.mass * p_.gravity * x(1);
  }

  std::vector<std::string> state_names() const { return {"q1", "q2", "q1_dot", "q2_dot"}; }
  std::vector<std::string> action_names() const { return {"u_l", "u_r", "u_u"}; }

private:
  LunarLanderParameters p_;
  double left_gain_ = 0.0, right_gain_ = 0.0, up_gain_ = 0.0;  // f_l / m, f_r / m, f_u / m
  Topology topology_;
  ActionSet<3> actions_;
};

// ---------------------------------------------------------------------------------------------
// Planar rigid body
// ---------------------------------------------------------------------------------------------

/// The frame in which the force of a planar rigid body's action is expressed.
enum class ForceFrame {
  world,  ///< u = (F1, F2, N): F in the inertial frame, exactly F(u) of (13.107)/(13.109)
  body,   ///< u = (F1, F2, N): F in the body frame, rotated by theta into the inertial frame
};

/// Parameters of the planar rigid body (13.109).
struct PlanarRigidBodyParameters {
  double mass = 1.0;     ///< m > 0
  double inertia = 1.0;  ///< I > 0, the scalar moment of inertia about the centre of mass (13.108)
  double max_force = 1.0;   ///< |F1|, |F2| <= max_force (positive, may be +infinity)
  double max_torque = 1.0;  ///< |N| <= max_torque (positive, may be +infinity)
  ForceFrame force_frame = ForceFrame::world;  ///< frame of (F1, F2)
};

/// The 2-D rigid body in the plane (13.109), x = (p1, p2, theta, v1, v2, omega), u = (F1, F2, N):
///
///     p1' = v1,   v1' = F1(u) / m
///     p2' = v2,   v2' = F2(u) / m
///     theta' = omega,   omega' = N(u) / I.
///
/// The text leaves the map u -> (F(u), N(u)) open: F is the total force through the centre of
/// mass in the inertial frame (13.107) and N the moment about it. With `ForceFrame::world` the
/// action is (F, N) itself; with `ForceFrame::body` the action's force is given in the body frame
/// (a thruster fixed to the body) and F(u) = R(theta) (u1, u2). The action set is the box
/// |u1|, |u2| <= max_force, |u3| <= max_torque (the text's disk (13.54) is not a box; a box is
/// what ActionSet represents). theta is an angle on S^1.
class PlanarRigidBody {
public:
  using State = Eigen::Matrix<double, 6, 1>;
  using Action = Eigen::Vector3d;
  using Configuration = Eigen::Vector3d;
  using StateJacobian = Eigen::Matrix<double, 6, 6>;
  using ActionJacobian = Eigen::Matrix<double, 6, 3>;

  explicit PlanarRigidBody(const PlanarRigidBodyParameters& p = {}) : p_(p) {
    check::positive(p.mass, "PlanarRigidBody", "mass");
    check::positive(p.inertia, "PlanarRigidBody", "inertia");
    detail::positive_bound(p.max_force, "PlanarRigidBody", "max_force");
    detail::positive_bound(p.max_torque, "PlanarRigidBody", "max_torque");
    if (p.force_frame != ForceFrame::world && p.force_frame != ForceFrame::body)
      check::fail("PlanarRigidBody", "force_frame must be world or body");
    inverse_mass_ = 1.0 / p.mass;
    inverse_inertia_ = 1.0 / p.inertia;
    topology_ = Topology(6);
    topology_.set_angle(2);
    actions_ = ActionSet<3>(Action(-p.max_force, -p.max_force, -p.max_torque),
                            Action(p.max_force, p.max_force, p.max_torque));
  }

  const PlanarRigidBodyParameters& parameters() const { return p_; }
  int state_dim() const { return 6; }
  int action_dim() const { return 3; }
  const Topology& topology() const { return topology_; }
  const ActionSet<3>& action_set() const { return actions_; }

  /// (13.109), with F(u) = (u1, u2) (world frame) or R(theta) (u1, u2) (body frame), N(u) = u3.
  State f(const State& x, const Action& u) const {
    double f1 = u(0), f2 = u(1);
    if (p_.force_frame == ForceFrame::body) {
      double s, c;
      math::sincos(x(2), s, c);
      f1 = c * u(0) - s * u(1);
      f2 = s * u(0) + c * u(1);
    }
    State xdot;
    xdot << x(3), x(4), x(5), inverse_mass_ * f1, inverse_mass_ * f2, inverse_inertia_ * u(2);
    return xdot;
  }

  /// df/dx: the shift p' = v, theta' = omega, plus dF/dtheta / m in the body frame.
  StateJacobian jacobian_x(const State& x, const Action& u) const {
    StateJacobian a = StateJacobian::Zero();
    a(0, 3) = a(1, 4) = a(2, 5) = 1.0;
    if (p_.force_frame == ForceFrame::body) {
      double s, c;
      math::sincos(x(2), s, c);
      a(3, 2) = inverse_mass_ * (-s * u(0) - c * u(1));
      a(4, 2) = inverse_mass_ * (c * u(0) - s * u(1));
    }
    return a;
  }
  /// df/du: 1/m times the identity (world) or R(theta) (body) on the force, 1/I on the torque.
  ActionJacobian jacobian_u(const State& x, const Action&) const {
    ActionJacobian b = ActionJacobian::Zero();
    if (p_.force_frame == ForceFrame::body) {
      double s, c;
      math::sincos(x(2), s, c);
      b(3, 0) = inverse_mass_ * c;
      b(3, 1) = -inverse_mass_ * s;
      b(4, 0) = inverse_mass_ * s;
      b(4, 1) = inverse_mass_ * c;
    } else {
      b(3, 0) = b(4, 1) = inverse_mass_;
    }
    b(5, 2) = inverse_inertia_;
    return b;
  }

  /// kappa(x) = (p1, p2, theta) in SE(2).
  Configuration configuration(const State& x) const { return x.head<3>(); }

  /// Kinetic energy m (v1^2 + v2^2) / 2 + I omega^2 / 2 ((13.70) plus (13.106) in the plane).
  double energy(const State& x) const {
    return 0.5 * p_.mass * (x(3) * x(3) + x(4) * x(4)) + 0.5 * p_.inertia * x(5) * x(5);
  }

  std::vector<std::string> state_names() const { return {"p1", "p2", "theta", "v1", "v2", "omega"}; }
  std::vector<std::string> action_names() const { return {"F1", "F2", "N"}; }

private:
  PlanarRigidBodyParameters p_;
  double inverse_mass_ = 0.0, inverse_inertia_ = 0.0;
  Topology topology_;
  ActionSet<3> actions_;
};

// ---------------------------------------------------------------------------------------------
// 3-D rigid body with thrusters
// ---------------------------------------------------------------------------------------------

/// One thruster of a 3-D rigid body, fixed to the body (Implementation 16).
struct Thruster {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();    ///< r_i: point of application, body frame, from the centre of mass
  Eigen::Vector3d direction = Eigen::Vector3d::UnitX();  ///< d_i: direction of the force, body frame (any non-zero length; normalised)
  double max_force = 1.0;                                ///< the thrust u_i lies in [0, max_force] (or [-max, max])
};

/// Parameters of the 3-D rigid body.
struct RigidBody3DParameters {
  double mass = 1.0;                                      ///< m > 0
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Identity();  ///< I: body-frame inertia matrix (13.90), symmetric positive definite
  std::vector<Thruster> thrusters;                        ///< at most RigidBody3D::max_thrusters
  /// False: u_i in [0, max_force_i] (a thruster only pushes). True: u_i in [-max_force_i,
  /// max_force_i] (a reversible thruster, or a pair of opposed ones on one line).
  bool bidirectional = false;
};

/// A free-floating rigid body in R^3 (Section 13.3.3) driven by body-fixed thrusters: the
/// spacecraft of Implementation 16 (L1623). State (13.104) with the scalar part a of the
/// quaternion added, 13 coordinates:
///
///     x = (p1, p2, p3, v1, v2, v3, a, b, c, d, omega1, omega2, omega3),
///
/// p the centre of mass and v its velocity (inertial frame), h = (a, b, c, d) the unit quaternion
/// of the orientation (R(h) maps body coordinates to inertial ones), omega the angular velocity in
/// the body frame. Action u = (u_1, ..., u_k), the thrust of each thruster. With thruster i at
/// body point r_i pushing along the unit body vector d_i:
///
///     F = R(h) sum_i u_i d_i  (inertial frame),     N = sum_i r_i x (u_i d_i)  (body frame)   (13.79)-(13.80)
///     p' = v,     v' = F / m                                                               (13.81)
///     I omega' = N - omega x (I omega)                                                     (13.98)
///     a' = -(w1 b + w2 c + w3 d)/2,  b' = (a w1 + w3 c - w2 d)/2,
///     c' = (a w2 + w1 d - w3 b)/2,   d' = (a w3 + w2 b - w1 c)/2                           (13.103)
///
/// (13.103) as printed has no `a` terms and no factor 1/2; the corrected form above is
/// h' = h * (0, omega) / 2 (quaternion product, body-frame omega). With a diagonal I, (13.98) is
/// (13.102); a general symmetric positive definite I is accepted. The quaternion block is a
/// `set_quaternion` block of the topology, so integrators renormalise it; f itself uses the
/// rotation of h / |h|, so a slightly non-unit h in an intermediate Runge-Kutta stage does not
/// scale the force.
///
/// Example: four thrusters in two opposed pairs. Each pair fired equally is a pure couple (about
/// body z for the first pair, about body y for the second); a single thruster also pushes the
/// centre of mass:
///
///     RigidBody3D body(2.0, Eigen::Vector3d(1, 2, 3).asDiagonal(),
///                      {Thruster{{1, 0, 0}, {0, 1, 0}, 1.0}, Thruster{{-1, 0, 0}, {0, -1, 0}, 1.0},
///                       Thruster{{0, 0, 1}, {1, 0, 0}, 2.0}, Thruster{{0, 0, -1}, {-1, 0, 0}, 2.0}});
///     RigidBody3D::Action u(4);
///     u << 0.5, 0.5, 1.0, 0.0;
class RigidBody3D {
public:
  static constexpr int max_thrusters = 16;
  using State = Eigen::Matrix<double, 13, 1>;
  /// One thrust per thruster: a run-time size with bounded storage (no heap).
  using Action = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, max_thrusters, 1>;
  using Configuration = Eigen::Matrix<double, 7, 1>;  ///< (p, h)

  explicit RigidBody3D(const RigidBody3DParameters& p = {}) : p_(p) { init(); }

  /// The body of mass `mass`, body-frame inertia matrix `inertia` and the given thrusters.
  RigidBody3D(double mass, const Eigen::Matrix3d& inertia, std::vector<Thruster> thrusters,
              bool bidirectional = false)
      : p_{mass, inertia, std::move(thrusters), bidirectional} {
    init();
  }

  const RigidBody3DParameters& parameters() const { return p_; }
  int state_dim() const { return 13; }
  int action_dim() const { return thruster_count_; }
  int thruster_count() const { return thruster_count_; }
  const Topology& topology() const { return topology_; }
  const ActionSet<Eigen::Dynamic>& action_set() const { return actions_; }

  /// The rotation matrix of the quaternion h / |h| (body to inertial frame). Uses the
  /// homogeneous form, so h need not be exactly unit.
  static Eigen::Matrix3d rotation(double a, double b, double c, double d) {
    const double s = 1.0 / (a * a + b * b + c * c + d * d);
    Eigen::Matrix3d r;
    r << s * (a * a + b * b - c * c - d * d), 2 * s * (b * c - a * d), 2 * s * (b * d + a * c),
        2 * s * (b * c + a * d), s * (a * a - b * b + c * c - d * d), 2 * s * (c * d - a * b),
        2 * s * (b * d - a * c), 2 * s * (c * d + a * b), s * (a * a - b * b - c * c + d * d);
    return r;
  }
  /// R(h) of the state's quaternion.
  static Eigen::Matrix3d rotation(const State& x) { return rotation(x(6), x(7), x(8), x(9)); }

  /// The resultant force and moment of the thrusters, both in the body frame:
  /// (sum_i u_i d_i, sum_i r_i x (u_i d_i)).
  std::pair<Eigen::Vector3d, Eigen::Vector3d> body_wrench(const Action& u) const {
    Eigen::Vector3d force = Eigen::Vector3d::Zero(), torque = Eigen::Vector3d::Zero();
    for (int i = 0; i < thruster_count_; ++i) {
      force += u(i) * directions_.col(i);
      torque += u(i) * moments_.col(i);
    }
    return {force, torque};
  }

  /// What f needs of the thrusts u, computed once for an action held over many steps: the
  /// body-frame acceleration F / m of the centre of mass and the angular acceleration I^-1 N that
  /// the thrusters' moment alone would cause.
  struct PreparedAction {
    Eigen::Vector3d acceleration_body;
    Eigen::Vector3d angular_acceleration;
  };

  PreparedAction prepare(const Action& u) const {
    const auto [force_body, torque] = body_wrench(u);
    return {inverse_mass_ * force_body, inverse_inertia_ * torque};
  }

  State f(const State& x, const Action& u) const { return f(x, prepare(u)); }

  /// (13.81), (13.98) and the corrected (13.103); see the class comment.
  KINOPLAN_ALWAYS_INLINE State f(const State& x, const PreparedAction& u) const {
    const double a = x(6), b = x(7), c = x(8), d = x(9);
    const double w1 = x(10), w2 = x(11), w3 = x(12);
    // R(h) F / m without forming R: with q = (b, c, d) and n = |h|^2,
    // R v = v + (2 / n) (a q x v + q x (q x v)) is the rotation by h / |h|.
    // (Written in scalars: Eigen would combine some of these products in 2-wide packets loaded
    // from scalar stores, which stalls on store forwarding.)
    const double v1 = u.acceleration_body(0), v2 = u.acceleration_body(1), v3 = u.acceleration_body(2);
    const double qv1 = c * v3 - d * v2, qv2 = d * v1 - b * v3, qv3 = b * v2 - c * v1;  // q x v
    const double t1 = a * qv1 + (c * qv3 - d * qv2);  // a q x v + q x (q x v)
    const double t2 = a * qv2 + (d * qv1 - b * qv3);
    const double t3 = a * qv3 + (b * qv2 - c * qv1);
    const double two_over_norm = 2.0 / ((a * a + b * b) + (c * c + d * d));
    const double acc1 = v1 + two_over_norm * t1, acc2 = v2 + two_over_norm * t2, acc3 = v3 + two_over_norm * t3;
    // (13.98): omega' = I^-1 N - I^-1 (omega x I omega).
    double dw1, dw2, dw3;
    if (principal_axes_) {
      // I = diag(I1, I2, I3), Euler's equations (13.102): omega1' = ((I2 - I3) omega2 omega3 + N1) / I1, ...
      dw1 = euler_gain_(0) * (w2 * w3) + u.angular_acceleration(0);
      dw2 = euler_gain_(1) * (w3 * w1) + u.angular_acceleration(1);
      dw3 = euler_gain_(2) * (w1 * w2) + u.angular_acceleration(2);
    } else {
      const Eigen::Vector3d omega(w1, w2, w3);
      const Eigen::Vector3d gyroscopic = inverse_inertia_ * omega.cross(p_.inertia * omega);
      dw1 = u.angular_acceleration(0) - gyroscopic(0);
      dw2 = u.angular_acceleration(1) - gyroscopic(1);
      dw3 = u.angular_acceleration(2) - gyroscopic(2);
    }
    State xdot;
    xdot << x(3), x(4), x(5), acc1, acc2, acc3,
        -0.5 * (w1 * b + w2 * c + w3 * d), 0.5 * (a * w1 + w3 * c - w2 * d),
        0.5 * (a * w2 + w1 * d - w3 * b), 0.5 * (a * w3 + w2 * b - w1 * c), dw1, dw2, dw3;
    return xdot;
  }

  /// kappa(x) = (p, h).
  Configuration configuration(const State& x) const {
    Configuration q;
    q << x(0), x(1), x(2), x(6), x(7), x(8), x(9);
    return q;
  }

  /// Kinetic energy m v.v / 2 + omega^T I omega / 2 ((13.70) and (13.106)); conserved when no
  /// thruster fires.
  double energy(const State& x) const {
    const Eigen::Vector3d v(x(3), x(4), x(5)), omega(x(10), x(11), x(12));
    return 0.5 * p_.mass * v.squaredNorm() + 0.5 * omega.dot(p_.inertia * omega);
  }

  /// Angular momentum about the centre of mass in the inertial frame, E = R(h) I omega
  /// ((13.91) with I(q) = R I R^T); constant when the thrusters exert no moment.
  Eigen::Vector3d angular_momentum_world(const State& x) const {
    const Eigen::Vector3d omega(x(10), x(11), x(12));
    return rotation(x) * (p_.inertia * omega);
  }

  std::vector<std::string> state_names() const {
    return {"p1", "p2", "p3", "v1", "v2", "v3", "a", "b", "c", "d", "omega1", "omega2", "omega3"};
  }
  std::vector<std::string> action_names() const {
    std::vector<std::string> names;
    for (int i = 0; i < thruster_count_; ++i) {
      std::string name = "u";  // (not "u" + ...: GCC 12 warns falsely, -Wrestrict)
      name += std::to_string(i + 1);
      names.push_back(std::move(name));
    }
    return names;
  }

private:
  using ThrusterColumns = Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::ColMajor, 3, max_thrusters>;

  void init() {
    constexpr std::string_view where = "RigidBody3D";
    check::positive(p_.mass, where, "mass");
    check::finite(p_.inertia, where, "inertia");
    const Eigen::Matrix3d& in = p_.inertia;
    const double scale = in.cwiseAbs().maxCoeff();
    for (int i = 0; i < 3; ++i)
      for (int j = i + 1; j < 3; ++j)
        if (std::fabs(in(i, j) - in(j, i)) > 1e-12 * scale)
          check::fail(where, "inertia must be symmetric, entries (" + std::to_string(i) + ", " +
                                 std::to_string(j) + ") and (" + std::to_string(j) + ", " +
                                 std::to_string(i) + ") are " + check::format_number(in(i, j)) + " and " +
                                 check::format_number(in(j, i)));
    // Sylvester's criterion: a symmetric matrix is positive definite iff its leading principal
    // minors are positive.
    const double minor1 = in(0, 0);
    const double minor2 = in(0, 0) * in(1, 1) - in(0, 1) * in(1, 0);
    const double minor3 = in.determinant();
    if (!(minor1 > 0.0 && minor2 > 0.0 && minor3 > 0.0))
      check::fail(where, "inertia must be positive definite, its leading principal minors are " +
                             check::format_number(minor1) + ", " + check::format_number(minor2) + ", " +
                             check::format_number(minor3));
    inverse_inertia_ = in.inverse();
    inverse_mass_ = 1.0 / p_.mass;
    // Principal axes along the body axes (the usual way a body is described): Euler's equations
    // (13.102) take 2 products per component instead of two 3x3 matrix products.
    principal_axes_ = in(0, 1) == 0.0 && in(0, 2) == 0.0 && in(1, 2) == 0.0;
    if (principal_axes_)
      euler_gain_ = {(in(1, 1) - in(2, 2)) / in(0, 0), (in(2, 2) - in(0, 0)) / in(1, 1),
                     (in(0, 0) - in(1, 1)) / in(2, 2)};

    if (p_.thrusters.size() > static_cast<std::size_t>(max_thrusters))
      check::fail(where, "thrusters has " + std::to_string(p_.thrusters.size()) + " entries, at most " +
                             std::to_string(max_thrusters) + " are supported");
    thruster_count_ = static_cast<int>(p_.thrusters.size());
    directions_ = ThrusterColumns::Zero(3, thruster_count_);
    moments_ = ThrusterColumns::Zero(3, thruster_count_);
    Eigen::VectorXd lower(thruster_count_), upper(thruster_count_);
    for (int i = 0; i < thruster_count_; ++i) {
      const Thruster& t = p_.thrusters[static_cast<std::size_t>(i)];
      const std::string name = "thrusters[" + std::to_string(i) + "]";
      check::finite(t.position, where, name + ".position");
      check::finite(t.direction, where, name + ".direction");
      const double length = t.direction.norm();
      if (!(length > 0.0) || !std::isfinite(length))
        check::fail(where, name + ".direction must be a non-zero vector");
      check::positive(t.max_force, where, name + ".max_force");
      const Eigen::Vector3d unit = t.direction / length;
      directions_.col(i) = unit;
      moments_.col(i) = t.position.cross(unit);
      upper(i) = t.max_force;
      lower(i) = p_.bidirectional ? -t.max_force : 0.0;
    }
    topology_ = Topology(13);
    topology_.set_quaternion(6);
    actions_ = ActionSet<Eigen::Dynamic>(lower, upper);
  }

  RigidBody3DParameters p_;
  int thruster_count_ = 0;
  double inverse_mass_ = 0.0;
  Eigen::Matrix3d inverse_inertia_ = Eigen::Matrix3d::Identity();
  bool principal_axes_ = true;                   // inertia diagonal
  Eigen::Vector3d euler_gain_ = Eigen::Vector3d::Zero();  // ((I2 - I3) / I1, (I3 - I1) / I2, (I1 - I2) / I3)
  ThrusterColumns directions_;  // d_i (unit), body frame
  ThrusterColumns moments_;     // r_i x d_i, body frame
  Topology topology_;
  ActionSet<Eigen::Dynamic> actions_;
};

// ---------------------------------------------------------------------------------------------
// Car with tire skidding
// ---------------------------------------------------------------------------------------------

/// Parameters of the skidding car (13.111)-(13.113). The defaults are the automotive values
/// given after (13.113); `max_steering` is ours (the text gives no bound on phi).
struct SkiddingCarParameters {
  double mass = 1460.0;     ///< m > 0 in kg
  double inertia = 2170.0;  ///< I > 0, yaw moment of inertia about the centre of mass in kg m^2 (printed "kg/m^2")
  double c_f = 17000.0;     ///< c_f > 0, front cornering stiffness in N/rad
  double c_r = 20000.0;     ///< c_r > 0, rear cornering stiffness in N/rad
  double a = 1.2;           ///< a > 0, distance from the centre of mass to the front axle in m
  double b = 1.5;           ///< b > 0, distance from the centre of mass to the rear axle in m
  double speed = 27.0;      ///< s > 0, the constant forward speed in m/s
  double max_steering = 0.5;  ///< |u_phi| <= max_steering in rad, in (0, pi/2)
};

/// The car with tire skidding (Jim Bernard's model, (13.111)-(13.113)): a rigid body in the
/// plane moving forward at the constant speed s while its tires skid sideways.
/// x = (x, y, theta, omega, v): (x, y) the centre of mass, theta the heading (angle on S^1), omega
/// = theta' the yaw rate, v the lateral (leftward, body frame) velocity of the centre of mass.
/// u = u_phi, the steering angle of the front wheels (positive to the left).
///
///     x' = s cos theta - v sin theta,    y' = s sin theta + v cos theta            (13.110)
///     theta' = omega
///     omega' = (a f_f - b f_r) / I
///     v' = -s omega + (f_f + f_r) / m                                              (13.111)
///
/// with the linear tire forces, each opposing its tire's slip angle alpha:
///
///     f_f = -c_f alpha_f,   alpha_f = (v + a omega) / s - phi                       (13.112), corrected
///     f_r = -c_r alpha_r,   alpha_r = (v - b omega) / s                             (13.113), corrected
///
/// As printed, f_f = c_f((v + a omega)/s + phi) and f_r = c_r (v - b omega)/s push the tires
/// along their slip instead of against it: with phi = 0 the (v, omega) dynamics then have a Jacobian
/// of positive trace ((c_f + c_r)/(m s) + (a^2 c_f + b^2 c_r)/(I s)), so straight driving is
/// unstable at every speed. The signs above are those of the standard linear bicycle model
/// (e.g. R. Rajamani, "Vehicle Dynamics and Control", Section 2.3), for which straight driving is
/// stable and the steady-state yaw rate under constant phi is s phi / (L + K s^2), L = a + b,
/// K = m (b c_r - a c_f) / (L c_f c_r) (tests/cpp/test_models_newton_euler.cpp).
/// (x, y) is taken as the centre of mass: (13.110) calls it the rear axle centre, but the lateral
/// velocity there is v - b omega, and v' = -s omega + F/m is the law of the centre of mass.
/// The text's optional integrator in front of the speed (a 6-D state) is not provided.
class SkiddingCar {
public:
  using State = Eigen::Matrix<double, 5, 1>;
  using Action = Eigen::Matrix<double, 1, 1>;
  using Configuration = Eigen::Vector3d;
  using StateJacobian = Eigen::Matrix<double, 5, 5>;
  using ActionJacobian = Eigen::Matrix<double, 5, 1>;

  explicit SkiddingCar(const SkiddingCarParameters& p = {}) : p_(p) {
    constexpr std::string_view where = "SkiddingCar";
    check::positive(p.mass, where, "mass");
    check::positive(p.inertia, where, "inertia");
    check::positive(p.c_f, where, "c_f");
    check::positive(p.c_r, where, "c_r");
    check::positive(p.a, where, "a");
    check::positive(p.b, where, "b");
    check::positive(p.speed, where, "speed");
    if (!(p.max_steering > 0.0 && p.max_steering < 0.5 * pi))
      check::fail(where, "max_steering must lie in (0, pi/2), got " + check::format_number(p.max_steering));
    topology_ = Topology(5);
    topology_.set_angle(2);
    actions_ = ActionSet<1>(Action(-p.max_steering), Action(p.max_steering));
  }

  const SkiddingCarParameters& parameters() const { return p_; }
  int state_dim() const { return 5; }
  int action_dim() const { return 1; }
  const Topology& topology() const { return topology_; }
  const ActionSet<1>& action_set() const { return actions_; }

  /// The front and rear lateral tire forces (f_f, f_r) of (13.112)-(13.113), corrected.
  Eigen::Vector2d tire_forces(const State& x, const Action& u) const {
    const double omega = x(3), v = x(4);
    return {p_.c_f * (u(0) - (v + p_.a * omega) / p_.speed), p_.c_r * (p_.b * omega - v) / p_.speed};
  }

  /// (13.111) with the corrected tire forces.
  State f(const State& x, const Action& u) const {
    double s, c;
    math::sincos(x(2), s, c);
    const double omega = x(3), v = x(4);
    const double f_front = p_.c_f * (u(0) - (v + p_.a * omega) / p_.speed);
    const double f_rear = p_.c_r * (p_.b * omega - v) / p_.speed;
    State xdot;
    xdot << p_.speed * c - v * s, p_.speed * s + v * c, omega, (p_.a * f_front - p_.b * f_rear) / p_.inertia,
        -p_.speed * omega + (f_front + f_rear) / p_.mass;
    return xdot;
  }

  /// df/dx in closed form.
  StateJacobian jacobian_x(const State& x, const Action&) const {
    double s, c;
    math::sincos(x(2), s, c);
    const double v = x(4), speed = p_.speed;
    // Partial derivatives of the tire forces.
    const double dff_domega = -p_.c_f * p_.a / speed, dff_dv = -p_.c_f / speed;
    const double dfr_domega = p_.c_r * p_.b / speed, dfr_dv = -p_.c_r / speed;
    StateJacobian j = StateJacobian::Zero();
    j(0, 2) = -speed * s - v * c;
    j(0, 4) = -s;
    j(1, 2) = speed * c - v * s;
    j(1, 4) = c;
    j(2, 3) = 1.0;
    j(3, 3) = (p_.a * dff_domega - p_.b * dfr_domega) / p_.inertia;
    j(3, 4) = (p_.a * dff_dv - p_.b * dfr_dv) / p_.inertia;
    j(4, 3) = -speed + (dff_domega + dfr_domega) / p_.mass;
    j(4, 4) = (dff_dv + dfr_dv) / p_.mass;
    return j;
  }
  /// df/du = (0, 0, 0, a c_f / I, c_f / m).
  ActionJacobian jacobian_u(const State&, const Action&) const {
    ActionJacobian j = ActionJacobian::Zero();
    j(3) = p_.a * p_.c_f / p_.inertia;
    j(4) = p_.c_f / p_.mass;
    return j;
  }

  /// kappa(x) = (x, y, theta).
  Configuration configuration(const State& x) const { return x.head<3>(); }

  /// Kinetic energy m (s^2 + v^2) / 2 + I omega^2 / 2. Its rate is the power of the tire forces,
  /// f_f (v + a omega) + f_r (v - b omega), plus that of the longitudinal force -m v omega which
  /// holds the speed at s (body-frame Newton's law m (s' - v omega) = F_x with s' = 0).
  double energy(const State& x) const {
    return 0.5 * p_.mass * (p_.speed * p_.speed + x(4) * x(4)) + 0.5 * p_.inertia * x(3) * x(3);
  }

  std::vector<std::string> state_names() const { return {"x", "y", "theta", "omega", "v"}; }
  std::vector<std::string> action_names() const { return {"u_phi"}; }

private:
  SkiddingCarParameters p_;
  Topology topology_;
  ActionSet<1> actions_;
};

}  // namespace kinoplan::systems
