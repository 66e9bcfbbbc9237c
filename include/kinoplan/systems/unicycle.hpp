#pragma once
/// \file unicycle.hpp
/// The simple unicycle (13.18), x = (x, y, theta), u = (u_s, u_omega):
///
///     x' = u_s cos theta,   y' = u_s sin theta,   theta' = u_omega.
///
/// X = C = R^2 x S^1 (kappa is the identity); |u_s| <= max_speed, |u_omega| <= max_turn_rate.

#include <Eigen/Core>
#include <cmath>
#include <string>
#include <vector>

#include "kinoplan/core/action_set.hpp"
#include "kinoplan/core/errors.hpp"
#include "kinoplan/core/topology.hpp"
#include "kinoplan/core/trig.hpp"

namespace kinoplan::systems {

/// What the f of a vehicle rolling along its heading needs of its action: the speed s of its
/// reference point and theta'. The simple car, the differential drive and the car with trailers
/// compute it once per held action (`prepare`, concepts.hpp).
struct HeadingMotion {
  double speed;
  double turn_rate;
};

/// x' = s cos theta, y' = s sin theta, theta' = omega: the common form of (13.15)-(13.18).
KINOPLAN_ALWAYS_INLINE Eigen::Vector3d heading_motion(const Eigen::Vector3d& x, const HeadingMotion& m) {
  double sin_theta, cos_theta;
  math::sincos(x(2), sin_theta, cos_theta);
  return {m.speed * cos_theta, m.speed * sin_theta, m.turn_rate};
}

struct UnicycleParameters {
  double max_speed = 1.0;      ///< bound on |u_s|
  double max_turn_rate = 1.0;  ///< bound on |u_omega|
};

class Unicycle {
public:
  using State = Eigen::Vector3d;
  using Action = Eigen::Vector2d;
  using Configuration = Eigen::Vector3d;

  explicit Unicycle(const UnicycleParameters& p = {}) : p_(p) {
    check::positive(p.max_speed, "Unicycle", "max_speed");
    check::positive(p.max_turn_rate, "Unicycle", "max_turn_rate");
    topology_ = Topology(3);
    topology_.set_angle(2);
    actions_ = ActionSet<2>(Action(-p.max_speed, -p.max_turn_rate), Action(p.max_speed, p.max_turn_rate));
  }

  const UnicycleParameters& parameters() const { return p_; }
  int state_dim() const { return 3; }
  int action_dim() const { return 2; }
  const Topology& topology() const { return topology_; }
  const ActionSet<2>& action_set() const { return actions_; }

  using PreparedAction = HeadingMotion;
  PreparedAction prepare(const Action& u) const { return {u(0), u(1)}; }

  /// (13.18).
  KINOPLAN_ALWAYS_INLINE State f(const State& x, const PreparedAction& u) const { return heading_motion(x, u); }
  State f(const State& x, const Action& u) const { return f(x, prepare(u)); }

  Configuration configuration(const State& x) const { return x; }

  std::vector<std::string> state_names() const { return {"x", "y", "theta"}; }
  std::vector<std::string> action_names() const { return {"u_s", "u_omega"}; }

private:
  UnicycleParameters p_;
  Topology topology_;
  ActionSet<2> actions_;
};

}  // namespace kinoplan::systems
