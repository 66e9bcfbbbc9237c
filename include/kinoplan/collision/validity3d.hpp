#pragma once
/// \file validity3d.hpp
/// X_free for systems moving a rigid body in R^3 (Formulation 14.1, item 4; Section 14.1.3): a
/// state x is valid when it lies inside the state bounds, satisfies every phase constraint
/// h_i(x) <= 0, and the robot body placed at kappa(x) = (p, h) does not overlap an obstacle
/// (X_obs by (14.2)). Segments between states are checked by bisection with a clearance
/// certificate (the idea of Section 5.3.4), shared with the planar checker (segment.hpp).
///
/// Also: `default_body(RigidBody3D)`, the uniform box with the spacecraft's mass and inertia
/// (the "spacecraft among boxes" of Implementation 12).

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/LU>  // determinant of the eigenvector matrix
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "kinoplan/collision/segment.hpp"
#include "kinoplan/collision/world3d.hpp"
#include "kinoplan/core/concepts.hpp"
#include "kinoplan/core/errors.hpp"
#include "kinoplan/core/trajectory.hpp"
#include "kinoplan/core/trig.hpp"
#include "kinoplan/systems/newton_euler.hpp"

namespace kinoplan::collision {

/// Validity checker for a system whose configuration is (p, h) in SE(3): p = kappa(x)(0..2) the
/// position of the body origin, h = kappa(x)(3..6) = (a, b, c, d) the orientation quaternion,
/// scalar part first, not necessarily unit (it is normalised; h = 0 is refused). systems::
/// RigidBody3D is such a system. Further configuration coordinates, if any, are ignored.
///
/// **State validity** (`is_valid`): bounds, then phase constraints, then collision.
///
/// **Segment validity** (`segment_valid`, `trajectory_valid`). Two states x0, x1 with poses
/// (p0, q0), (p1, q1) (unit quaternions) are joined by
///     p(s) = p0 + s (p1 - p0),   q(s) = q0 exp(s theta u / 2),   s in [0, 1],
/// where q0^-1 q1' = exp(theta u / 2) with q1' = +-q1 chosen so that q0 . q1' >= 0: q and -q are
/// the same rotation, and this sign gives the short way round, theta = 2 atan2(|vec|, |w|) of
/// q0^-1 q1 in [0, pi] (the rotation angle between the two orientations). This is slerp from q0
/// to q1'. Along it the body turns at the constant rate theta about the fixed world axis R0 u
/// through the body origin. A body point b (in the body frame, |b| <= r = bounding_radius())
/// sits at x(s) = p(s) + R(s) b, so its speed is |x'(s)| <= |p1 - p0| + theta |R(s) b| <=
/// |p1 - p0| + r theta: its rotational part travels on a circle of radius at most r, and the
/// straight-line (chord) distance between two positions is at most the arc between them. So
/// between parameters s_a < s_b every point moves by at most
///     M(s_a, s_b) = (s_b - s_a) (|p1 - p0| + r theta),
/// and by at most the fraction lambda M of it from s_a to s_a + lambda (s_b - s_a).
///
/// Certificate: if the body at s_a and s_b has clearances c_a, c_b and M < c_a + c_b, no pose in
/// between touches an obstacle (a robot point in an obstacle at fraction lambda would have moved
/// at least c_a from s_a and at least c_b from s_b; see segment.hpp). The checker bisects [0, 1]
/// (first_collision of segment.hpp) until every piece carries the certificate or a checked pose
/// collides; a piece whose motion bound is at most `tolerance` (a length in the workspace) is
/// accepted without certificate. What is guaranteed:
///
/// - A segment reported invalid really has a colliding pose (a checked sample that collides), or
///   an endpoint violating bounds or phase constraints. No false alarms.
/// - A segment reported valid has no pose at which any point of the body lies deeper than
///   tolerance / 2 inside the obstacle region: in an accepted piece every body point is within
///   M / 2 <= tolerance / 2 of its position at one of the two collision-free ends. In particular
///   a body point crossing a solid wall of thickness w > tolerance is caught. What can be missed:
///   obstacle parts at most `tolerance` thick where they are crossed, or obstacles grazed to a
///   depth <= tolerance / 2, and only inside a piece of motion bound <= tolerance.
/// - Triangle meshes are surfaces (see TriangleMesh): "inside" a mesh is not an obstacle, so a
///   mesh wall is crossed only when a body point passes through a triangle, and the guarantee for
///   meshes is that a segment reported valid never has a body point farther than tolerance / 2
///   beyond the mesh surface on a crossing. Use solid shapes for thick obstacles.
/// - The clearances are the lower bounds of World3D::clearance_bound (separating axes, bounding
///   balls, exact ball-box distances; World3D::clearance itself with meshes): a lower bound keeps
///   the certificate sound and only costs more bisection where it is loose. If they overestimate
///   the true distance by at most delta (rounding), a certified piece can penetrate by less than
///   delta.
/// - Bounds and phase constraints are checked at the states given (both ends of a segment, every
///   sample of a trajectory), not between them: the checker knows only the pose between samples.
///
/// Cost: about 2 M(0, 1) / tolerance clearance queries in the worst case (motion near
/// obstacles), a few when clearance is large. The bisection does not allocate (fixed stack, and
/// M / tolerance > 2^60 is refused with kinoplan::invalid_argument).
///
/// Thread safety: all const members may run concurrently (World3D's queries are const-safe);
/// the world must outlive the checker.
template <System S>
class SpatialValidityChecker {
public:
  using State = typename S::State;
  using Constraint = typename StateConstraints<State>::Constraint;

  /// A position and unit orientation in SE(3).
  struct Pose {
    Eigen::Vector3d position;
    Eigen::Quaterniond orientation;
  };

  /// `tolerance` > 0: the motion length below which segment bisection stops (see the class doc).
  /// `bounds`: optional, both vectors of dimension sys.state_dim(), lower <= upper, no NaN.
  /// `phase_constraints`: h_i with h_i(x) <= 0 meaning allowed; none may be empty.
  SpatialValidityChecker(const World3D& world, Body3D body, S sys, double tolerance,
                         std::optional<StateBounds> bounds = std::nullopt,
                         std::vector<Constraint> phase_constraints = {})
      : world_(&world), body_(std::move(body)), sys_(std::move(sys)), tolerance_(tolerance),
        constraints_(sys_.state_dim(), std::move(bounds), std::move(phase_constraints), "SpatialValidityChecker") {
    using Config = std::decay_t<decltype(sys_.configuration(std::declval<const State&>()))>;
    static_assert(Config::SizeAtCompileTime == Eigen::Dynamic || Config::SizeAtCompileTime >= 7,
                  "SpatialValidityChecker needs a configuration (p1, p2, p3, a, b, c, d, ...) of at least 7 coordinates");
    check::positive(tolerance, "SpatialValidityChecker", "tolerance");
    radius_ = body_.bounding_radius();
  }

  const S& system() const { return sys_; }
  const Body3D& body() const { return body_; }
  double tolerance() const { return tolerance_; }

  /// The pose: position kappa(x)(0..2) and the normalised quaternion of kappa(x)(3..6). Throws on
  /// a state of the wrong dimension, a non-finite state, a zero quaternion, or a configuration of
  /// fewer than 7 coordinates.
  Pose pose(const State& x) const {
    validate(x, "SpatialValidityChecker::pose", "x");
    return pose_unchecked(x);
  }

  /// In bounds, every h_i(x) <= 0 (a NaN h_i counts as violated), and collision-free.
  bool is_valid(const State& x) const {
    validate(x, "SpatialValidityChecker::is_valid", "x");
    if (!constraints_.satisfied(x)) return false;
    const Pose p = pose_unchecked(x);
    return !world_->collides(body_, p.position, p.orientation);
  }

  /// Bounds and phase constraints only (no collision).
  bool satisfies_constraints(const State& x) const {
    validate(x, "SpatialValidityChecker::satisfies_constraints", "x");
    return constraints_.satisfied(x);
  }

  /// World3D::clearance of the body at pose(x): 0 in contact, +inf in an empty world.
  double clearance(const State& x) const {
    validate(x, "SpatialValidityChecker::clearance", "x");
    const Pose p = pose_unchecked(x);
    return world_->clearance(body_, p.position, p.orientation);
  }

  /// Both states valid and the pose segment between them collision-free in the sense of the class
  /// documentation.
  bool segment_valid(const State& x0, const State& x1) const {
    validate(x0, "SpatialValidityChecker::segment_valid", "x0");
    validate(x1, "SpatialValidityChecker::segment_valid", "x1");
    if (!is_valid(x0) || !is_valid(x1)) return false;
    return !first_collision(pose_unchecked(x0), pose_unchecked(x1), false).has_value();
  }

  /// The longest valid prefix of the path x[0], ..., x[n] (a primitive's states): the largest
  /// k <= n such that x[0..k] are valid (is_valid) and every segment between consecutive states
  /// is free (segment_valid); -1 when x[0] itself is invalid. The answers of segment_valid step by
  /// step, with each state's clearance computed once: it serves both segments that meet there,
  /// and a positive clearance also decides that the state does not collide (segment_valid asks
  /// the world five times per segment: collides at both ends, then both clearances and the far
  /// end's collision once more).
  int valid_prefix(const State* x, int n) const {
    if (n < 0) check::fail("SpatialValidityChecker::valid_prefix", "n must be non-negative, got " + std::to_string(n));
    validate(x[0], "SpatialValidityChecker::valid_prefix", "x[0]");
    Pose before = pose_unchecked(x[0]);
    double clearance_before = 0.0;
    if (!constraints_.satisfied(x[0]) || !free_clearance(before, clearance_before)) return -1;
    for (int k = 1; k <= n; ++k) {
      validate(x[k], "SpatialValidityChecker::valid_prefix", "x[k]");
      const Pose after = pose_unchecked(x[k]);
      double clearance_after = 0.0;
      if (!constraints_.satisfied(x[k]) || !free_clearance(after, clearance_after)) return k - 1;
      const Eigen::Vector3d dp = after.position - before.position;
      const Relative rel = relative(before, after);
      const double motion = dp.norm() + radius_ * rel.angle;  // M(0, 1), see the class doc
      if (!(motion < clearance_before + clearance_after)) {  // not certified at once
        check_segment_motion(motion, tolerance_, "SpatialValidityChecker::valid_prefix");
        auto collides = [&](double s) {
          return world_->collides(body_, before.position + s * dp, turned(before.orientation, rel, s));
        };
        auto clearance = [&](double s) {
          return world_->clearance_bound(body_, before.position + s * dp, turned(before.orientation, rel, s));
        };
        if (collision::bisect_segment(motion, tolerance_, clearance_before, clearance_after, std::nullopt, collides,
                                      clearance, false))
          return k - 1;
      }
      before = after;
      clearance_before = clearance_after;
    }
    return n;
  }

  /// Checks every sample (is_valid) and every segment between consecutive samples (as
  /// segment_valid). The first invalid time is the earliest (in the order of the samples)
  /// sample time, or interpolated time of a colliding checked pose, found: an invalid sample at
  /// t_k; or t_k + s (t_{k+1} - t_k) for the smallest colliding bisection parameter s found. The
  /// pose region before it on that segment is valid in the sense of the class doc, so for a first
  /// contact at time t*, the reported time lies in [t*, t* + duration of one accepted piece].
  template <int N, int M>
  TrajectoryValidity trajectory_valid(const StateTrajectory<N, M>& trajectory) const {
    return check_trajectory<State>(
        trajectory, sys_.state_dim(), [this](const State& x) { return is_valid(x); },
        [this](const State& a, const State& b) { return first_collision(pose_unchecked(a), pose_unchecked(b), true); },
        "SpatialValidityChecker::trajectory_valid");
  }

  /// The pose at parameter s in [0, 1] of the segment from pose a to pose b, exactly as the
  /// segment checks form it (position linear, orientation slerp the short way).
  static Pose interpolate(const Pose& a, const Pose& b, double s) {
    const Relative rel = relative(a, b);
    return {a.position + s * (b.position - a.position), turned(a.orientation, rel, s)};
  }

  /// The rotation angle in [0, pi] between two orientations (q and -q are the same rotation).
  static double rotation_angle(const Eigen::Quaterniond& q0, const Eigen::Quaterniond& q1) {
    return relative(Pose{Eigen::Vector3d::Zero(), q0}, Pose{Eigen::Vector3d::Zero(), q1}).angle;
  }

private:
  /// q0^-1 q1' = exp(angle axis / 2), with the sign of q1 giving angle <= pi.
  struct Relative {
    double angle;
    Eigen::Vector3d axis;
  };

  static Relative relative(const Pose& a, const Pose& b) {
    Eigen::Quaterniond d = a.orientation.conjugate() * b.orientation;
    if (d.w() < 0.0) d.coeffs() = -d.coeffs();  // the short way: q1' = -q1
    const double v = d.vec().norm();
    // atan2 keeps full accuracy for small and large angles alike (acos(w) does not near 0).
    const double angle = 2.0 * std::atan2(v, d.w());
    const Eigen::Vector3d axis = v > 0.0 ? Eigen::Vector3d(d.vec() / v) : Eigen::Vector3d::UnitX();
    return {angle, axis};
  }

  static Eigen::Quaterniond turned(const Eigen::Quaterniond& q0, const Relative& rel, double s) {
    double sh, ch;
    math::sincos(0.5 * s * rel.angle, sh, ch);
    const Eigen::Quaterniond step(ch, sh * rel.axis.x(), sh * rel.axis.y(), sh * rel.axis.z());
    return q0 * step;
  }

  void validate(const State& x, const char* where, const std::string& name) const {
    check::dimension(x.size(), sys_.state_dim(), where, name);
    check::finite(x, where, name);
  }

  // A lower bound on the clearance of the body at pose p into `out` (World3D::clearance_bound);
  // false when it collides (bound 0 and World3D::collides).
  bool free_clearance(const Pose& p, double& out) const {
    out = world_->clearance_bound(body_, p.position, p.orientation);
    return out > 0.0 || !world_->collides(body_, p.position, p.orientation);
  }

  Pose pose_unchecked(const State& x) const {
    const auto q = sys_.configuration(x);
    if (q.size() < 7)
      check::fail("SpatialValidityChecker", "the configuration has " + std::to_string(q.size()) +
                                                " coordinates, expected at least 7 (p1, p2, p3, a, b, c, d)");
    // Eigen's Quaternion(w, x, y, z) takes the scalar first, as the state does.
    const Eigen::Quaterniond h(q(3), q(4), q(5), q(6));
    const double norm = h.norm();
    if (!(norm > 0.0)) check::fail("SpatialValidityChecker", "the orientation quaternion (a, b, c, d) is zero");
    return {Eigen::Vector3d(q(0), q(1), q(2)), Eigen::Quaterniond(h.coeffs() / norm)};
  }

  // The segment's pose path, its motion bound, and the shared bisection of segment.hpp.
  std::optional<double> first_collision(const Pose& a, const Pose& b, bool earliest) const {
    const Eigen::Vector3d dp = b.position - a.position;
    const Relative rel = relative(a, b);
    const double motion = dp.norm() + radius_ * rel.angle;  // M(0, 1), see the class doc
    auto collides = [&](double s) {
      return world_->collides(body_, a.position + s * dp, turned(a.orientation, rel, s));
    };
    auto clearance = [&](double s) {
      return world_->clearance_bound(body_, a.position + s * dp, turned(a.orientation, rel, s));
    };
    return collision::first_collision(motion, tolerance_, collides, clearance, earliest,
                                      "SpatialValidityChecker::segment_valid");
  }

  const World3D* world_;
  Body3D body_;
  S sys_;
  double tolerance_;
  StateConstraints<State> constraints_;
  double radius_ = 0.0;
};

static_assert(ValidityChecker<SpatialValidityChecker<systems::RigidBody3D>, systems::RigidBody3D::State>);

/// The uniform solid box with the mass m and inertia matrix I of a RigidBody3D, centred on its
/// centre of mass (the body origin). A box of side lengths (a1, a2, a3) along its axes has the
/// principal moments I1 = m (a2^2 + a3^2) / 12, I2 = m (a1^2 + a3^2) / 12, I3 = m (a1^2 + a2^2) / 12,
/// so a1^2 = 6 (I2 + I3 - I1) / m, a2^2 = 6 (I1 + I3 - I2) / m, a3^2 = 6 (I1 + I2 - I3) / m. For a
/// diagonal I the box is axis-aligned; otherwise I = V diag(I1, I2, I3) V^T (eigen-decomposition,
/// V made a proper rotation) and the box's axes are V's columns. Throws kinoplan::invalid_argument
/// unless I1 + I2 > I3 for every ordering of the principal moments (strict triangle inequality:
/// otherwise no box, not even a flat one of positive volume, has this inertia).
inline Body3D default_body(const systems::RigidBody3D& sys) {
  const double m = sys.parameters().mass;
  const Eigen::Matrix3d& inertia = sys.parameters().inertia;
  Eigen::Vector3d moments;
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();
  const bool diagonal = inertia(0, 1) == 0.0 && inertia(0, 2) == 0.0 && inertia(1, 2) == 0.0 &&
                        inertia(1, 0) == 0.0 && inertia(2, 0) == 0.0 && inertia(2, 1) == 0.0;
  if (diagonal) {
    moments = inertia.diagonal();
  } else {
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(inertia);
    if (eig.info() != Eigen::Success) check::fail("default_body", "inertia eigen-decomposition failed");
    moments = eig.eigenvalues();
    axes = eig.eigenvectors();
    // The eigenvectors are orthonormal; flipping one column makes det = +1 without changing I.
    if (axes.determinant() < 0.0) axes.col(2) = -axes.col(2);
  }
  Eigen::Vector3d size;
  for (int i = 0; i < 3; ++i) {
    const double squared = 6.0 * (moments.sum() - 2.0 * moments(i)) / m;  // 6 (I_j + I_k - I_i) / m
    if (!(squared > 0.0))
      check::fail("default_body", "inertia with principal moments (" + check::format_number(moments(0)) + ", " +
                                      check::format_number(moments(1)) + ", " + check::format_number(moments(2)) +
                                      ") is not that of a box: the sum of any two must exceed the third (moment " +
                                      std::to_string(i) + " fails)");
    size(i) = std::sqrt(squared);
  }
  // Round-off in the eigenvectors can leave R^T R - I around 1e-16; Box3 accepts up to 1e-9.
  return Body3D(Box3(Eigen::Vector3d::Zero(), size, axes));
}

}  // namespace kinoplan::collision
