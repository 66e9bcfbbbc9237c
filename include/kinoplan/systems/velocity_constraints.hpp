#pragma once
/// \file velocity_constraints.hpp
/// "Other examples of velocity constraints" (Section 13.1.3): pushing a box, flying an airplane,
/// rolling a ball on a plate and a configuration trapped on a circle. All four are kinematic
/// (X = C, kappa is the identity) and come with closed-form Jacobians of f.

#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "kinoplan/core/action_set.hpp"
#include "kinoplan/core/errors.hpp"
#include "kinoplan/core/topology.hpp"
#include "kinoplan/core/trig.hpp"

namespace kinoplan::systems {

// ---------------------------------------------------------------------------------------------
// Pushing a box
// ---------------------------------------------------------------------------------------------

struct BoxPusherParameters {
  double a = -0.5;          ///< most negative (rightward) steering angle, a < 0, a > -pi/2
  double b = 0.5;           ///< most positive (leftward) steering angle, b > 0, b < pi/2
  double wheelbase = 1.0;   ///< L > 0
  double max_speed = 1.0;   ///< u_s in [0, max_speed]
};

/// Stable pushing of a box (Section 13.1.3, Lynch and Mason): the robot and the box move as one
/// rigid body that drives like a simple car restricted to forward motion. The book derives it from
/// the differential drive (13.17) with s > 0 and the rotation variable psi in [a, b], a < 0 < b,
/// [a, b] inside [-pi/2, pi/2], and notes that it is "similar to the Dubins car ... the maximum
/// steering angle in the left and right directions may be different". Since (13.17) becomes the
/// simple car (13.15) under u_psi = tan(u_phi) (remark after (13.17)), the model used here is the
/// simple car (13.15), corrected (theta' uses the steering action), with the asymmetric steering
/// interval:
///
///     x' = u_s cos theta,  y' = u_s sin theta,  theta' = (u_s / L) tan u_psi,
///     U = [0, max_speed] x [a, b].
///
/// The tightest turns have radius L / tan(b) to the left and L / tan(|a|) to the right. Reverse
/// speeds are outside U: the robot would leave the box behind.
class BoxPusher {
public:
  using State = Eigen::Vector3d;
  using Action = Eigen::Vector2d;
  using Configuration = Eigen::Vector3d;
  using StateJacobian = Eigen::Matrix3d;
  using ActionJacobian = Eigen::Matrix<double, 3, 2>;

  explicit BoxPusher(const BoxPusherParameters& p = {}) : p_(p) {
    constexpr const char* where = "BoxPusher";
    check::finite(p.a, where, "a");
    check::finite(p.b, where, "b");
    if (!(p.a < 0.0) || !(p.a > -pi / 2))
      check::fail(where, "a must lie in (-pi/2, 0), got " + check::format_number(p.a));
    if (!(p.b > 0.0) || !(p.b < pi / 2))
      check::fail(where, "b must lie in (0, pi/2), got " + check::format_number(p.b));
    check::positive(p.wheelbase, where, "wheelbase");
    check::positive(p.max_speed, where, "max_speed");
    topology_ = Topology(3);
    topology_.set_angle(2);
    actions_ = ActionSet<2>(Action(0.0, p.a), Action(p.max_speed, p.b));
  }

  const BoxPusherParameters& parameters() const { return p_; }
  int state_dim() const { return 3; }
  int action_dim() const { return 2; }
  const Topology& topology() const { return topology_; }
  const ActionSet<2>& action_set() const { return actions_; }

  /// Radius of the tightest left turn, L / tan(b).
  double min_left_radius() const { return p_.wheelbase / std::tan(p_.b); }
  /// Radius of the tightest right turn, L / tan(|a|).
  double min_right_radius() const { return p_.wheelbase / std::tan(-p_.a); }

  /// (13.15), corrected: theta' = (u_s / L) tan(u_psi).
  State f(const State& x, const Action& u) const {
    double sin_theta, cos_theta, sin_psi, cos_psi;
    math::sincos(x(2), sin_theta, cos_theta);
    math::sincos(u(1), sin_psi, cos_psi);
    return {u(0) * cos_theta, u(0) * sin_theta, u(0) * sin_psi / (cos_psi * p_.wheelbase)};
  }

  StateJacobian jacobian_x(const State& x, const Action& u) const {
    double sin_theta, cos_theta;
    math::sincos(x(2), sin_theta, cos_theta);
    StateJacobian j = StateJacobian::Zero();
    j(0, 2) = -u(0) * sin_theta;
    j(1, 2) = u(0) * cos_theta;
    return j;
  }

  ActionJacobian jacobian_u(const State& x, const Action& u) const {
    double sin_theta, cos_theta;
    math::sincos(x(2), sin_theta, cos_theta);
    const double tan_psi = std::tan(u(1));
    ActionJacobian j = ActionJacobian::Zero();
    j(0, 0) = cos_theta;
    j(1, 0) = sin_theta;
    j(2, 0) = tan_psi / p_.wheelbase;
    j(2, 1) = u(0) * (1.0 + tan_psi * tan_psi) / p_.wheelbase;  // d tan / d psi = 1 + tan^2
    return j;
  }

  Configuration configuration(const State& x) const { return x; }

  std::vector<std::string> state_names() const { return {"x", "y", "theta"}; }
  std::vector<std::string> action_names() const { return {"u_s", "u_psi"}; }

private:
  BoxPusherParameters p_;
  Topology topology_;
  ActionSet<2> actions_;
};

// ---------------------------------------------------------------------------------------------
// Flying an airplane
// ---------------------------------------------------------------------------------------------

struct AirplaneParameters {
  double speed = 1.0;           ///< fixed forward speed in the xy plane, > 0 (the book uses 1)
  double max_climb_rate = 1.0;  ///< |u_z| <= max_climb_rate
  double max_yaw_rate = 1.0;    ///< |u_omega| <= max_yaw_rate
};

/// The Dubins airplane (13.20), x = (x, y, z, theta), u = (u_z, u_omega):
///
///     x' = V cos theta,  y' = V sin theta,  z' = u_z,  theta' = u_omega,
///
/// with the fixed speed V (1 in the book). (13.20), corrected: the prose names the steering action
/// u_phi but the equation (and this model) uses the yaw rate u_omega. A constant action with
/// u_z != 0 and u_omega != 0 traces a helix about a vertical axis of radius V / |u_omega|.
/// X = C = R^3 x S^1.
class Airplane {
public:
  using State = Eigen::Vector4d;
  using Action = Eigen::Vector2d;
  using Configuration = Eigen::Vector4d;
  using StateJacobian = Eigen::Matrix4d;
  using ActionJacobian = Eigen::Matrix<double, 4, 2>;

  explicit Airplane(const AirplaneParameters& p = {}) : p_(p) {
    check::positive(p.speed, "Airplane", "speed");
    check::positive(p.max_climb_rate, "Airplane", "max_climb_rate");
    check::positive(p.max_yaw_rate, "Airplane", "max_yaw_rate");
    topology_ = Topology(4);
    topology_.set_angle(3);
    actions_ = ActionSet<2>(Action(-p.max_climb_rate, -p.max_yaw_rate), Action(p.max_climb_rate, p.max_yaw_rate));
  }

  const AirplaneParameters& parameters() const { return p_; }
  int state_dim() const { return 4; }
  int action_dim() const { return 2; }
  const Topology& topology() const { return topology_; }
  const ActionSet<2>& action_set() const { return actions_; }

  /// (13.20), corrected (theta' = u_omega), with speed V.
  State f(const State& x, const Action& u) const {
    double sin_theta, cos_theta;
    math::sincos(x(3), sin_theta, cos_theta);
    return {p_.speed * cos_theta, p_.speed * sin_theta, u(0), u(1)};
  }

  StateJacobian jacobian_x(const State& x, const Action&) const {
    double sin_theta, cos_theta;
    math::sincos(x(3), sin_theta, cos_theta);
    StateJacobian j = StateJacobian::Zero();
    j(0, 3) = -p_.speed * sin_theta;
    j(1, 3) = p_.speed * cos_theta;
    return j;
  }

  ActionJacobian jacobian_u(const State&, const Action&) const {
    ActionJacobian j = ActionJacobian::Zero();
    j(2, 0) = 1.0;
    j(3, 1) = 1.0;
    return j;
  }

  Configuration configuration(const State& x) const { return x; }

  std::vector<std::string> state_names() const { return {"x", "y", "z", "theta"}; }
  std::vector<std::string> action_names() const { return {"u_z", "u_omega"}; }

private:
  AirplaneParameters p_;
  Topology topology_;
  ActionSet<2> actions_;
};

// ---------------------------------------------------------------------------------------------
// Rolling a ball
// ---------------------------------------------------------------------------------------------

struct PlateBallParameters {
  double radius = 1.0;    ///< rho > 0
  double max_rate = 1.0;  ///< |u_1|, |u_2| <= max_rate
};

/// A ball rolling on a plane without slipping or spinning (13.21), in the book's symbols and
/// order x = (theta, phi, x, y, psi), u = (u_1, u_2):
///
///     theta' = -u_2,
///     phi'   = u_1 / cos theta,
///     x'     = -rho (u_1 sin psi + u_2 cos psi),
///     y'     = -rho (u_1 cos psi - u_2 sin psi),
///     psi'   = -u_1 tan theta.
///
/// (theta, phi) are spherical coordinates of the contact point in the ball frame, theta a
/// latitude; (x, y) the contact point in the plane; psi the orientation of the ball about the
/// contact normal. The chart is singular at the poles cos theta = 0, where phi' and psi' blow up:
/// theta is therefore a real coordinate, its bounds [-pi/2, pi/2] mark the chart (a validity
/// question; f is not finite on the boundary). phi and psi are angles. C = R^2 x SO(3) in these
/// coordinates; X = C.
class PlateBall {
public:
  using State = Eigen::Matrix<double, 5, 1>;
  using Action = Eigen::Vector2d;
  using Configuration = State;
  using StateJacobian = Eigen::Matrix<double, 5, 5>;
  using ActionJacobian = Eigen::Matrix<double, 5, 2>;

  explicit PlateBall(const PlateBallParameters& p = {}) : p_(p) {
    check::positive(p.radius, "PlateBall", "radius");
    check::positive(p.max_rate, "PlateBall", "max_rate");
    topology_ = Topology(5);
    topology_.set_real(0, -pi / 2, pi / 2).set_angle(1).set_angle(4);
    actions_ = ActionSet<2>(Action(-p.max_rate, -p.max_rate), Action(p.max_rate, p.max_rate));
  }

  const PlateBallParameters& parameters() const { return p_; }
  int state_dim() const { return 5; }
  int action_dim() const { return 2; }
  const Topology& topology() const { return topology_; }
  const ActionSet<2>& action_set() const { return actions_; }

  /// (13.21).
  State f(const State& x, const Action& u) const {
    double sin_theta, cos_theta, sin_psi, cos_psi;
    math::sincos(x(0), sin_theta, cos_theta);
    math::sincos(x(4), sin_psi, cos_psi);
    const double rho = p_.radius;
    State xdot;
    xdot << -u(1), u(0) / cos_theta, -rho * (u(0) * sin_psi + u(1) * cos_psi),
        -rho * (u(0) * cos_psi - u(1) * sin_psi), -u(0) * sin_theta / cos_theta;
    return xdot;
  }

  StateJacobian jacobian_x(const State& x, const Action& u) const {
    double sin_theta, cos_theta, sin_psi, cos_psi;
    math::sincos(x(0), sin_theta, cos_theta);
    math::sincos(x(4), sin_psi, cos_psi);
    const double rho = p_.radius, sec2 = 1.0 / (cos_theta * cos_theta);
    StateJacobian j = StateJacobian::Zero();
    j(1, 0) = u(0) * sin_theta * sec2;                      // d(u1 / cos) / d theta
    j(4, 0) = -u(0) * sec2;                                 // d(-u1 tan) / d theta
    j(2, 4) = -rho * (u(0) * cos_psi - u(1) * sin_psi);
    j(3, 4) = rho * (u(0) * sin_psi + u(1) * cos_psi);
    return j;
  }

  ActionJacobian jacobian_u(const State& x, const Action&) const {
    double sin_theta, cos_theta, sin_psi, cos_psi;
    math::sincos(x(0), sin_theta, cos_theta);
    math::sincos(x(4), sin_psi, cos_psi);
    const double rho = p_.radius;
    ActionJacobian j;
    j << 0.0, -1.0,                        //
        1.0 / cos_theta, 0.0,              //
        -rho * sin_psi, -rho * cos_psi,    //
        -rho * cos_psi, rho * sin_psi,     //
        -sin_theta / cos_theta, 0.0;
    return j;
  }

  Configuration configuration(const State& x) const { return x; }

  std::vector<std::string> state_names() const { return {"theta", "phi", "x", "y", "psi"}; }
  std::vector<std::string> action_names() const { return {"u1", "u2"}; }

private:
  PlateBallParameters p_;
  Topology topology_;
  ActionSet<2> actions_;
};

// ---------------------------------------------------------------------------------------------
// Trapped on a surface
// ---------------------------------------------------------------------------------------------

struct CircleTrappedParameters {
  double max_rate = 1.0;  ///< |u| <= max_rate; may be infinite (the book's U = R)
};

/// A completely integrable (holonomic) model (13.22), x = (x, y), scalar u:
///
///     x' = y u,   y' = -x u.
///
/// Every trajectory stays on the circle x^2 + y^2 = r^2 through its start (13.23)-(13.25); a
/// constant u turns the polar angle by -u t (clockwise for u > 0).
class CircleTrapped {
public:
  using State = Eigen::Vector2d;
  using Action = Eigen::Matrix<double, 1, 1>;
  using Configuration = Eigen::Vector2d;
  using StateJacobian = Eigen::Matrix2d;
  using ActionJacobian = Eigen::Vector2d;

  explicit CircleTrapped(const CircleTrappedParameters& p = {}) : p_(p) {
    if (std::isnan(p.max_rate) || !(p.max_rate > 0.0))
      check::fail("CircleTrapped", "max_rate must be positive, got " + check::format_number(p.max_rate));
    topology_ = Topology(2);
    actions_ = ActionSet<1>(Action(-p.max_rate), Action(p.max_rate));
  }

  const CircleTrappedParameters& parameters() const { return p_; }
  int state_dim() const { return 2; }
  int action_dim() const { return 1; }
  const Topology& topology() const { return topology_; }
  const ActionSet<1>& action_set() const { return actions_; }

  /// (13.22).
  State f(const State& x, const Action& u) const { return {x(1) * u(0), -x(0) * u(0)}; }

  StateJacobian jacobian_x(const State&, const Action& u) const {
    StateJacobian j;
    j << 0.0, u(0), -u(0), 0.0;
    return j;
  }

  ActionJacobian jacobian_u(const State& x, const Action&) const { return {x(1), -x(0)}; }

  Configuration configuration(const State& x) const { return x; }

  std::vector<std::string> state_names() const { return {"x", "y"}; }
  std::vector<std::string> action_names() const { return {"u"}; }

private:
  CircleTrappedParameters p_;
  Topology topology_;
  ActionSet<1> actions_;
};

}  // namespace kinoplan::systems
