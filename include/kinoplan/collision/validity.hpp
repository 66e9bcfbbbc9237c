#pragma once
/// \file validity.hpp
/// X_free for planar systems (Formulation 14.1, item 4; Section 14.1.3): a state x is valid when
/// it lies inside the state bounds, satisfies every phase constraint h_i(x) <= 0, and no body of
/// the robot placed at kappa(x) overlaps an obstacle (X_obs by (14.2)). Segments between states
/// are checked by bisection with a clearance certificate (the idea of Section 5.3.4).
///
/// The robot is a Robot2D (robot2d.hpp): a rigid footprint at the pose (x, y, theta) = the first
/// three coordinates of `sys.configuration(x)` (unicycle, simple car, differential drive, ...), a
/// car with trailers placed by the trailer angles and hitch lengths, or the links of a planar arm
/// placed by forward kinematics. The configuration must have at least robot.configuration_dim()
/// coordinates; further coordinates are ignored.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <concepts>
#include <cstddef>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "kinoplan/collision/robot2d.hpp"
#include "kinoplan/collision/segment.hpp"
#include "kinoplan/collision/world.hpp"
#include "kinoplan/core/concepts.hpp"
#include "kinoplan/core/errors.hpp"
#include "kinoplan/core/topology.hpp"
#include "kinoplan/core/trajectory.hpp"
#include "kinoplan/systems/unicycle.hpp"  // for the concept check at the end

namespace kinoplan::collision {

/// What PlanarValidityChecker needs of a system: a `State` type (an Eigen column vector),
/// `state_dim()`, and `configuration(x)` = kappa(x) returning an Eigen column vector of doubles.
/// Every kinoplan::System satisfies it; so does a type-erased wrapper that offers only these.
template <class S>
concept ConfigurationSystem = requires(const S& sys, const typename S::State& x) {
  typename S::State;
  { sys.state_dim() } -> std::convertible_to<int>;
  { sys.configuration(x) };
};

/// Validity checker for a planar robot (Robot2D) attached to a system's configuration.
///
/// **State validity** (`is_valid`): bounds, then phase constraints, then collision of each body
/// (any body overlapping an obstacle makes the state invalid).
///
/// **Clearance**: the smallest World2D::clearance over the bodies (0 in contact, +inf in an
/// empty world).
///
/// **Segment validity** (`segment_valid`, `trajectory_valid`). Two states x0, x1 are joined by the
/// robot's straight segment in configuration space (Robot2D::segment): q(s) = q0 + s delta,
/// delta = q1 - q0 with every angle the short way round, s in [0, 1]; for a rigid robot that is
/// p(s) = p0 + s (p1 - p0), theta(s) = theta0 + s wrap(theta1 - theta0). Robot2D derives for each
/// body i a motion bound M_i: between parameters s_a < s_b no point of body i moves farther than
/// M_i (s_b - s_a), and by at most the fraction lambda of it from s_a to s_a + lambda (s_b - s_a)
/// (rigid: M = |p1 - p0| + r |dtheta|, translation plus chord <= arc of the rotation; trailers and
/// links: see Robot2D).
///
/// Each body is checked on its own, with its own motion bound and clearance (a body's pieces are
/// certified sooner than with the robot's largest bound and smallest clearance, which would also
/// be a valid certificate). Certificate for body i: if it has clearances c_a, c_b at s_a and s_b
/// and M_i (s_b - s_a) < c_a + c_b, no pose in between touches an obstacle. Proof: a point of the
/// body in an obstacle at fraction lambda would have moved at least c_a from s_a and at least c_b
/// from s_b, so lambda M >= c_a and (1 - lambda) M >= c_b with M = M_i (s_b - s_a), i.e.
/// M >= c_a + c_b. The segment is free when every body is.
///
/// The checker bisects [0, 1] iteratively per body (segment.hpp's first_collision: explicit
/// stack, depth-first, earliest part first) until every piece carries the certificate or a
/// checked pose collides. A piece whose motion bound M_i (s_b - s_a) is at most `tolerance` (a
/// length in the workspace) is not split further: both its ends have been checked
/// collision-free, and it is accepted without certificate. What is guaranteed:
///
/// - A segment reported invalid really has a colliding configuration (a checked sample at which a
///   body collides), or an endpoint violating bounds or phase constraints. No false alarms.
/// - A segment reported valid has no configuration at which any point of any body lies deeper
///   than tolerance / 2 inside the obstacle region (depth of a point = its distance to the nearest
///   point outside every obstacle): in an accepted piece every point of the body is within
///   M / 2 <= tolerance / 2 of its position at one of the two collision-free ends. In particular,
///   if a point of the robot crosses a wall of thickness w > tolerance (from free space on one side
///   to free space on the other) it passes depth w / 2 > tolerance / 2, so the segment is reported
///   invalid. What can be missed: obstacle parts at most `tolerance` thick where they are crossed
///   (e.g. a wall of width <= tolerance), or obstacles grazed to a depth <= tolerance / 2, and
///   only inside a piece whose two checked, collision-free ends are at most `tolerance` of
///   motion bound apart.
/// - The clearances are those of World2D::clearance (planar closed forms, exact up to rounding:
///   errors of about 4e-15 in its tests). If they
///   overestimate the true distance by at most delta, a certified piece can penetrate by less than
///   delta (2 depth <= M - c_a - c_b + 2 delta).
/// - Bounds and phase constraints are checked at the states given (both ends of a segment, every
///   sample of a trajectory), not between them: the checker knows only the configuration between
///   samples, not the rest of the state.
/// - Collisions between bodies of the robot (a trailer against the car, two links) are not
///   checked.
///
/// Cost: about 2 sum_i M_i(0, 1) / tolerance clearance queries in the worst case (motion near
/// obstacles), a few per body when clearance is large. The bisection itself does not allocate (its
/// stack is a fixed std::array: depth at most log2(M_i / tolerance) + 2, and M_i / tolerance >
/// 2^60 is refused with kinoplan::invalid_argument), nor do the poses (fixed-capacity lists);
/// World2D's queries do not allocate either (tests/cpp/test_allocation.cpp); states or
/// configurations of dynamic size are copied on the heap.
///
/// Phase constraints are std::function: they are called once per state check, not in the inner
/// loop of the bisection, so the indirect call is acceptable in this slice.
///
/// Thread safety: all const members may run concurrently (World2D's queries are const-safe);
/// the world must outlive the checker.
template <ConfigurationSystem S>
class PlanarValidityChecker {
public:
  using State = typename S::State;
  using Constraint = typename StateConstraints<State>::Constraint;

  /// `robot`: the bodies placed at sys.configuration(x). `tolerance` > 0: the motion length below
  /// which segment bisection stops (see the class doc). `bounds`: optional, both vectors of
  /// dimension sys.state_dim(), lower <= upper, no NaN. `phase_constraints`: h_i with h_i(x) <= 0
  /// meaning allowed; none may be empty. A system whose configuration has a fixed size below
  /// robot.configuration_dim() is refused here; with a dynamic size, at the first query.
  PlanarValidityChecker(const World2D& world, Robot2D robot, S sys, double tolerance,
                        std::optional<StateBounds> bounds = std::nullopt,
                        std::vector<Constraint> phase_constraints = {})
      : world_(&world), robot_(std::move(robot)), sys_(std::move(sys)), tolerance_(tolerance),
        constraints_(sys_.state_dim(), std::move(bounds), std::move(phase_constraints), "PlanarValidityChecker") {
    check::positive(tolerance, "PlanarValidityChecker", "tolerance");
    using Config = std::decay_t<decltype(sys_.configuration(std::declval<const State&>()))>;
    if constexpr (Config::SizeAtCompileTime != Eigen::Dynamic)
      if (Config::SizeAtCompileTime < robot_.configuration_dim()) fail_short(Config::SizeAtCompileTime);
  }

  /// A rigid footprint at the pose (x, y, theta) = the first three configuration coordinates:
  /// the same as passing Robot2D::rigid(footprint).
  PlanarValidityChecker(const World2D& world, Footprint footprint, S sys, double tolerance,
                        std::optional<StateBounds> bounds = std::nullopt,
                        std::vector<Constraint> phase_constraints = {})
      : PlanarValidityChecker(world, Robot2D::rigid(std::move(footprint)), std::move(sys), tolerance,
                              std::move(bounds), std::move(phase_constraints)) {}

  const S& system() const { return sys_; }
  const Robot2D& robot() const { return robot_; }
  /// Body 0 of the robot: the footprint of a rigid robot, the car of a trailer chain, the first
  /// link of an arm.
  const Footprint& footprint() const { return robot_.body(0); }
  double tolerance() const { return tolerance_; }
  const World2D& world() const { return *world_; }

  /// The pose of body 0: (x, y, theta) = the first three coordinates of kappa(x) for rigid robots
  /// and trailer chains. Throws on a state of the wrong dimension, a non-finite state, or a
  /// configuration of fewer than robot().configuration_dim() coordinates.
  Eigen::Vector3d pose(const State& x) const {
    validate(x, "PlanarValidityChecker::pose", "x");
    Pose2DList poses;
    poses_unchecked(x, poses);
    return poses[0];
  }

  /// The poses of all bodies at kappa(x) (Robot2D::poses). Throws as pose().
  void poses(const State& x, Pose2DList& out) const {
    validate(x, "PlanarValidityChecker::poses", "x");
    poses_unchecked(x, out);
  }

  /// In bounds, every h_i(x) <= 0 (a NaN h_i counts as violated), and no body collides.
  bool is_valid(const State& x) const {
    validate(x, "PlanarValidityChecker::is_valid", "x");
    return satisfies_unchecked(x) && !collides_unchecked(x);
  }

  /// Bounds and phase constraints only (no collision).
  bool satisfies_constraints(const State& x) const {
    validate(x, "PlanarValidityChecker::satisfies_constraints", "x");
    return satisfies_unchecked(x);
  }

  /// The smallest World2D::clearance over the bodies at kappa(x): 0 in contact, +inf in an empty
  /// world.
  double clearance(const State& x) const {
    validate(x, "PlanarValidityChecker::clearance", "x");
    Pose2DList poses;
    poses_unchecked(x, poses);
    double c = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < poses.size(); ++i) c = std::min(c, world_->clearance(robot_.body(i), poses[i]));
    return c;
  }

  /// Both states valid and the configuration segment between them collision-free in the sense of
  /// the class documentation.
  bool segment_valid(const State& x0, const State& x1) const {
    validate(x0, "PlanarValidityChecker::segment_valid", "x0");
    validate(x1, "PlanarValidityChecker::segment_valid", "x1");
    if (!is_valid(x0) || !is_valid(x1)) return false;
    return !first_collision(x0, x1, false).has_value();
  }

  /// The longest valid prefix of the path x[0], ..., x[n] (a primitive's states): the largest
  /// k <= n such that x[0..k] are valid (is_valid) and every segment between consecutive states
  /// is free (segment_valid); -1 when x[0] itself is invalid. The answers of segment_valid step by
  /// step (up to the rounding of s = 1 on a segment against the state itself), at about a fifth of
  /// the world queries: each state's clearance is computed once and serves both segments that
  /// meet there, and a positive clearance also decides that the state does not collide.
  int valid_prefix(const State* x, int n) const {
    if (n < 0) check::fail("PlanarValidityChecker::valid_prefix", "n must be non-negative, got " + std::to_string(n));
    validate(x[0], "PlanarValidityChecker::valid_prefix", "x[0]");
    if (!satisfies_unchecked(x[0])) return -1;
    Pose2DList poses;
    MotionBounds clearance_before, clearance_after;
    if (!body_clearances(x[0], poses, clearance_before)) return -1;
    auto q_before = configuration_of(x[0]);
    MotionBounds motion;
    for (int k = 1; k <= n; ++k) {
      validate(x[k], "PlanarValidityChecker::valid_prefix", "x[k]");
      if (!satisfies_unchecked(x[k]) || !body_clearances(x[k], poses, clearance_after)) return k - 1;
      const auto q_after = configuration_of(x[k]);
      const RobotSegment seg = robot_.segment(q_before, q_after);
      robot_.motion_bounds(seg, motion);
      for (std::size_t i = 0; i < robot_.body_count(); ++i) {
        if (motion[i] < clearance_before[i] + clearance_after[i]) continue;  // certified at once
        check_segment_motion(motion[i], tolerance_, "PlanarValidityChecker::valid_prefix");
        const Footprint& body = robot_.body(i);
        Pose2DList at;
        auto pose_at = [&](double s) -> const Eigen::Vector3d& {
          robot_.poses(seg, s, at);
          return at[i];
        };
        if (collision::bisect_segment(
                motion[i], tolerance_, clearance_before[i], clearance_after[i], std::nullopt,
                [&](double s) { return world_->collides(body, pose_at(s)); },
                [&](double s) { return world_->clearance(body, pose_at(s)); }, false))
          return k - 1;
      }
      clearance_before = clearance_after;
      q_before = q_after;
    }
    return n;
  }

  /// Checks every sample (is_valid) and every segment between consecutive samples (as
  /// segment_valid). The first invalid time is the earliest (in the order of the samples; times
  /// may decrease, as after reverse-time simulation) sample time, or interpolated time of a
  /// colliding checked configuration, found: an invalid sample at t_k; or t_k + s (t_{k+1} - t_k)
  /// for the smallest colliding bisection parameter s found over all bodies. The segment before
  /// it is valid in the sense of the class doc, so for a first contact at time t*, the reported
  /// time lies in [t*, t* + duration of one accepted piece] (a piece of motion <= tolerance).
  template <int N, int M>
  TrajectoryValidity trajectory_valid(const StateTrajectory<N, M>& trajectory) const {
    return check_trajectory<State>(
        trajectory, sys_.state_dim(), [this](const State& x) { return is_valid(x); },
        [this](const State& a, const State& b) { return first_collision(a, b, true); },
        "PlanarValidityChecker::trajectory_valid");
  }

private:
  void validate(const State& x, const char* where, const std::string& name) const {
    check::dimension(x.size(), sys_.state_dim(), where, name);
    check::finite(x, where, name);
  }

  bool satisfies_unchecked(const State& x) const { return constraints_.satisfied(x); }

  [[noreturn]] void fail_short(Eigen::Index got) const {
    check::fail("PlanarValidityChecker", "the configuration has " + std::to_string(got) +
                                             " coordinates, expected at least " +
                                             std::to_string(robot_.configuration_dim()) + " " +
                                             robot_.configuration_names());
  }

  // kappa(x), checked for length (the message names the checker and the coordinates it reads).
  auto configuration_of(const State& x) const {
    auto q = sys_.configuration(x);
    if (q.size() < robot_.configuration_dim()) fail_short(q.size());
    return q;
  }

  void poses_unchecked(const State& x, Pose2DList& out) const {
    const auto q = configuration_of(x);
    robot_.poses(q, out);
  }

  // The clearance of every body at kappa(x) into `out`; false when a body collides (clearance 0
  // and World2D::collides).
  bool body_clearances(const State& x, Pose2DList& poses, MotionBounds& out) const {
    poses_unchecked(x, poses);
    out.resize(poses.size());
    for (std::size_t i = 0; i < poses.size(); ++i) {
      out[i] = world_->clearance(robot_.body(i), poses[i]);
      if (out[i] <= 0.0 && world_->collides(robot_.body(i), poses[i])) return false;
    }
    return true;
  }


  bool collides_unchecked(const State& x) const {
    Pose2DList poses;
    poses_unchecked(x, poses);
    for (std::size_t i = 0; i < poses.size(); ++i)
      if (world_->collides(robot_.body(i), poses[i])) return true;
    return false;
  }

  // The segment's configuration path, the motion bound of each body, and the shared bisection of
  // segment.hpp, body by body. The robot's collision parameters are the union of the bodies', so
  // the earliest over the robot is the smallest of the bodies' earliest.
  std::optional<double> first_collision(const State& x0, const State& x1, bool earliest) const {
    const auto q0 = configuration_of(x0);
    const auto q1 = configuration_of(x1);
    const RobotSegment seg = robot_.segment(q0, q1);
    MotionBounds motion;
    robot_.motion_bounds(seg, motion);
    std::optional<double> found;
    Pose2DList poses;
    for (std::size_t i = 0; i < robot_.body_count(); ++i) {
      const Footprint& body = robot_.body(i);
      auto pose_at = [&](double s) -> const Eigen::Vector3d& {
        robot_.poses(seg, s, poses);
        return poses[i];
      };
      const std::optional<double> hit = collision::first_collision(
          motion[i], tolerance_, [&](double s) { return world_->collides(body, pose_at(s)); },
          [&](double s) { return world_->clearance(body, pose_at(s)); }, earliest,
          "PlanarValidityChecker::segment_valid");
      if (hit) {
        if (!earliest) return hit;
        if (!found || *hit < *found) found = hit;
      }
    }
    return found;
  }

  const World2D* world_;
  Robot2D robot_;
  S sys_;
  double tolerance_;
  StateConstraints<State> constraints_;
};

static_assert(ValidityChecker<PlanarValidityChecker<systems::Unicycle>, systems::Unicycle::State>);

}  // namespace kinoplan::collision
