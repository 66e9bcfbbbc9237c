#pragma once
/// \file pendulum.hpp
/// The pendulum with linear drag and a thruster (Example 13.8), x = (theta, theta'):
///
///     x1' = x2
///     x2' = -(g / L) sin x1 - (k / m) x2 + u_f / (m L)                          (13.65)
///
/// which is (13.62) for k = 0, u_f = 0 and (13.64) for u_f = 0. theta is an angle on S^1, measured
/// from the downward vertical.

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

struct PendulumParameters {
  double length = 1.0;   ///< L > 0, length of the massless string
  double mass = 1.0;     ///< m > 0, mass of the particle
  double gravity = 9.81; ///< g >= 0
  double drag = 0.0;     ///< k >= 0, linear drag coefficient of (13.63)
  double max_thrust = std::numeric_limits<double>::infinity();  ///< |u_f| <= max_thrust
};

class Pendulum {
public:
  using State = Eigen::Vector2d;
  using Action = Eigen::Matrix<double, 1, 1>;
  using Configuration = Eigen::Matrix<double, 1, 1>;

  explicit Pendulum(const PendulumParameters& p = {}) : p_(p) {
    check::positive(p.length, "Pendulum", "length");
    check::positive(p.mass, "Pendulum", "mass");
    check::non_negative(p.gravity, "Pendulum", "gravity");
    check::non_negative(p.drag, "Pendulum", "drag");
    if (std::isnan(p.max_thrust) || !(p.max_thrust > 0.0))
      check::fail("Pendulum", "max_thrust must be positive, got " + check::format_number(p.max_thrust));
    topology_ = Topology(2);
    topology_.set_angle(0);
    actions_ = ActionSet<1>(Action(-p.max_thrust), Action(p.max_thrust));
  }

  const PendulumParameters& parameters() const { return p_; }
  int state_dim() const { return 2; }
  int action_dim() const { return 1; }
  const Topology& topology() const { return topology_; }
  const ActionSet<1>& action_set() const { return actions_; }

  /// (13.65).
  State f(const State& x, const Action& u) const {
    return {x(1), -gravity_over_length_ * math::sin(x(0)) - drag_over_mass_ * x(1) + thrust_gain_ * u(0)};
  }

  Configuration configuration(const State& x) const { return Configuration(x(0)); }

  /// Mechanical energy E = m L^2 theta'^2 / 2 - m g L cos theta, conserved when k = 0, u_f = 0.
  double energy(const State& x) const {
    return 0.5 * p_.mass * p_.length * p_.length * x(1) * x(1) -
           p_.mass * p_.gravity * p_.length * std::cos(x(0));
  }

  std::vector<std::string> state_names() const { return {"theta", "theta_dot"}; }
  std::vector<std::string> action_names() const { return {"u_f"}; }

private:
  PendulumParameters p_;
  // Coefficients of (13.65), computed once: g / L, k / m and 1 / (m L).
  double gravity_over_length_ = p_.gravity / p_.length;
  double drag_over_mass_ = p_.drag / p_.mass;
  double thrust_gain_ = 1.0 / (p_.mass * p_.length);
  Topology topology_;
  ActionSet<1> actions_;
};

}  // namespace kinoplan::systems
