#pragma once
/// \file validity.hpp
/// X_free for planar systems (Formulation 14.1, item 4; Section 14.1.3): a state x is valid when
/// it lies inside the state bounds, satisfies every phase constraint h_i(x) <= 0, and the robot's
/// footprint placed at kappa(x) does not overlap an obstacle (X_obs by (14.2)). Segments between
/// states are checked by bisection with a clearance certificate (the idea of Section 5.3.4).
///
/// The pose used for collision is the first three coordinates (x, y, theta) of
/// `sys.configuration(x)`; the configuration must have at least 3 coordinates (unicycle, simple car,
/// differential drive, trailer car: kappa = (x, y, theta, ...); further coordinates, such as
/// trailer angles, are ignored by this checker).

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstddef>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "kinoplan/collision/segment.hpp"
#include "kinoplan/collision/world.hpp"
#include "kinoplan/core/concepts.hpp"
#include "kinoplan/core/errors.hpp"
#include "kinoplan/core/topology.hpp"
#include "kinoplan/core/trajectory.hpp"
#include "kinoplan/systems/unicycle.hpp"  // for the concept check at the end

namespace kinoplan::collision {

/// Validity checker for a system whose configuration begins with a planar pose (x, y, theta).
///
/// **State validity** (`is_valid`): bounds, then phase constraints, then collision.
///
/// **Segment validity** (`segment_valid`, `trajectory_valid`). Two states x0, x1 are joined by the
/// straight line in pose space: p(s) = p0 + s (p1 - p0), theta(s) = theta0 + s wrap(theta1 -
/// theta0) (the short way round), s in [0, 1]. With r = footprint.bounding_radius(), between
/// parameters s_a < s_b every point of the footprint moves by at most
///     M(s_a, s_b) = (s_b - s_a) (|p1 - p0| + r |dtheta|)
/// (translation plus chord <= arc of the rotation), and by at most the fraction lambda M of it
/// from s_a to s_a + lambda (s_b - s_a).
///
/// Certificate: if the footprint at s_a and s_b has clearances c_a, c_b and M < c_a + c_b, no pose
/// in between touches an obstacle. Proof: a robot point in an obstacle at fraction lambda would
/// have moved at least c_a from s_a and at least c_b from s_b, so lambda M >= c_a and
/// (1 - lambda) M >= c_b, i.e. M >= c_a + c_b.
///
/// The checker bisects [0, 1] iteratively (explicit stack, depth-first, earliest part first)
/// until every piece carries the certificate or a checked pose collides. A piece whose motion
/// bound M is at most `tolerance` (a length in the workspace) is not split further: both its ends
/// have been checked collision-free, and it is accepted without certificate. What is guaranteed:
///
/// - A segment reported invalid really has a colliding pose (a checked sample that collides),
///   or an endpoint violating bounds or phase constraints. No false alarms.
/// - A segment reported valid has no pose at which any point of the robot lies deeper than
///   tolerance / 2 inside the obstacle region (depth of a point = its distance to the nearest
///   point outside every obstacle): in an accepted piece every robot point is within M / 2 <=
///   tolerance / 2 of its position at one of the two collision-free ends. In particular, if a
///   point of the robot crosses a wall of thickness w > tolerance (from free space on one side to
///   free space on the other) it passes depth w / 2 > tolerance / 2, so the segment is reported
///   invalid. What can be missed: obstacle parts at most `tolerance` thick where they are crossed
///   (e.g. a wall of width <= tolerance), or obstacles grazed to a depth <= tolerance / 2, and
///   only inside a piece whose two checked, collision-free ends are at most `tolerance` of
///   motion bound apart.
/// - The clearances are those of World2D::clearance (FCL; errors below 1e-8 in its tests). If they
///   overestimate the true distance by at most delta, a certified piece can penetrate by less than
///   delta (2 depth <= M - c_a - c_b + 2 delta).
/// - Bounds and phase constraints are checked at the states given (both ends of a segment, every
///   sample of a trajectory), not between them: the checker knows only the pose between samples.
///
/// Cost: about 2 M(0, 1) / tolerance clearance queries in the worst case (motion near obstacles),
/// a few when clearance is large. The bisection itself does not allocate (its stack is a fixed
/// std::array: depth at most log2(M / tolerance) + 2, and M / tolerance > 2^60 is refused with
/// kinoplan::invalid_argument); World2D's queries may allocate inside FCL's narrow phase, and
/// states of dynamic size are copied on the heap.
///
/// Phase constraints are std::function: they are called once per state check, not in the inner
/// loop of the bisection, so the indirect call is acceptable in this slice.
///
/// Thread safety: all const members may run concurrently (World2D's queries are const-safe);
/// the world must outlive the checker.
template <System S>
class PlanarValidityChecker {
public:
  using State = typename S::State;
  using Constraint = typename StateConstraints<State>::Constraint;

  /// `tolerance` > 0: the motion length below which segment bisection stops (see the class doc).
  /// `bounds`: optional, both vectors of dimension sys.state_dim(), lower <= upper, no NaN.
  /// `phase_constraints`: h_i with h_i(x) <= 0 meaning allowed; none may be empty.
  PlanarValidityChecker(const World2D& world, Footprint footprint, S sys, double tolerance,
                        std::optional<StateBounds> bounds = std::nullopt,
                        std::vector<Constraint> phase_constraints = {})
      : world_(&world), footprint_(std::move(footprint)), sys_(std::move(sys)), tolerance_(tolerance),
        constraints_(sys_.state_dim(), std::move(bounds), std::move(phase_constraints), "PlanarValidityChecker") {
    using Config = std::decay_t<decltype(sys_.configuration(std::declval<const State&>()))>;
    static_assert(Config::SizeAtCompileTime == Eigen::Dynamic || Config::SizeAtCompileTime >= 3,
                  "PlanarValidityChecker needs a configuration (x, y, theta, ...) of at least 3 coordinates");
    check::positive(tolerance, "PlanarValidityChecker", "tolerance");
    radius_ = footprint_.bounding_radius();
  }

  const S& system() const { return sys_; }
  const Footprint& footprint() const { return footprint_; }
  double tolerance() const { return tolerance_; }

  /// The pose (x, y, theta): the first three coordinates of kappa(x). Throws on a state of the
  /// wrong dimension, a non-finite state, or a configuration of fewer than 3 coordinates.
  Eigen::Vector3d pose(const State& x) const {
    validate(x, "PlanarValidityChecker::pose", "x");
    return pose_unchecked(x);
  }

  /// In bounds, every h_i(x) <= 0 (a NaN h_i counts as violated), and collision-free.
  bool is_valid(const State& x) const {
    validate(x, "PlanarValidityChecker::is_valid", "x");
    return satisfies_unchecked(x) && !world_->collides(footprint_, pose_unchecked(x));
  }

  /// Bounds and phase constraints only (no collision).
  bool satisfies_constraints(const State& x) const {
    validate(x, "PlanarValidityChecker::satisfies_constraints", "x");
    return satisfies_unchecked(x);
  }

private:
  bool satisfies_unchecked(const State& x) const { return constraints_.satisfied(x); }

public:
  /// World2D::clearance of the footprint at pose(x): 0 in contact, +inf in an empty world.
  double clearance(const State& x) const {
    validate(x, "PlanarValidityChecker::clearance", "x");
    return world_->clearance(footprint_, pose_unchecked(x));
  }

  /// Both states valid and the pose segment between them collision-free in the sense of the class
  /// documentation.
  bool segment_valid(const State& x0, const State& x1) const {
    validate(x0, "PlanarValidityChecker::segment_valid", "x0");
    validate(x1, "PlanarValidityChecker::segment_valid", "x1");
    if (!is_valid(x0) || !is_valid(x1)) return false;
    return !first_collision(pose_unchecked(x0), pose_unchecked(x1), false).has_value();
  }

  /// Checks every sample (is_valid) and every segment between consecutive samples (as
  /// segment_valid). The first invalid time is the earliest (in the order of the samples; times
  /// may decrease, as after reverse-time simulation) sample time, or interpolated time of a
  /// colliding checked pose, found: an invalid sample at t_k; or t_k + s (t_{k+1} - t_k) for the
  /// smallest colliding bisection parameter s found. The pose region before it on that segment
  /// is valid in the sense of the class doc, so for a first contact at time t*, the reported time
  /// lies in [t*, t* + duration of one accepted piece] (a piece of motion <= tolerance).
  template <int N, int M>
  TrajectoryValidity trajectory_valid(const StateTrajectory<N, M>& trajectory) const {
    return check_trajectory<State>(
        trajectory, sys_.state_dim(), [this](const State& x) { return is_valid(x); },
        [this](const State& a, const State& b) { return first_collision(pose_unchecked(a), pose_unchecked(b), true); },
        "PlanarValidityChecker::trajectory_valid");
  }

private:
  void validate(const State& x, const char* where, const std::string& name) const {
    check::dimension(x.size(), sys_.state_dim(), where, name);
    check::finite(x, where, name);
  }

  Eigen::Vector3d pose_unchecked(const State& x) const {
    const auto q = sys_.configuration(x);
    if (q.size() < 3)
      check::fail("PlanarValidityChecker", "the configuration has " + std::to_string(q.size()) +
                                               " coordinates, expected at least 3 (x, y, theta)");
    return {q(0), q(1), q(2)};
  }

  // The segment's pose path, its motion bound, and the shared bisection of segment.hpp.
  std::optional<double> first_collision(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                        bool earliest) const {
    const Eigen::Vector2d dp = b.head<2>() - a.head<2>();
    const double dtheta = wrap_angle(b(2) - a(2));
    const double motion = dp.norm() + radius_ * std::abs(dtheta);  // M(0, 1)
    auto pose_at = [&](double s) -> Eigen::Vector3d {
      return {a(0) + s * dp.x(), a(1) + s * dp.y(), a(2) + s * dtheta};
    };
    return collision::first_collision(
        motion, tolerance_, [&](double s) { return world_->collides(footprint_, pose_at(s)); },
        [&](double s) { return world_->clearance(footprint_, pose_at(s)); }, earliest,
        "PlanarValidityChecker::segment_valid");
  }

  const World2D* world_;
  Footprint footprint_;
  S sys_;
  double tolerance_;
  StateConstraints<State> constraints_;
  double radius_ = 0.0;
};

static_assert(ValidityChecker<PlanarValidityChecker<systems::Unicycle>, systems::Unicycle::State>);

}  // namespace kinoplan::collision
