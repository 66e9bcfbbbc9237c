#pragma once
/// \file robot2d.hpp
/// Planar robots made of one or more rigid bodies placed by the system's kinematics: the map
/// from a configuration q (kappa(x), Formulation 14.1 item 3) to the poses of the bodies whose
/// union is the robot A(q) of (4.34).
///
/// Four linkages:
///
/// - `rigid`: one body at the pose (x, y, theta) = q[0..2] (unicycle, simple car, differential
///   drive, ...).
/// - `translating`: one body at the pose (x, y, 0), q = (x, y, ...): a body that translates only
///   (a point mass among polygons, Implementation 11, whose configuration has no angle).
/// - `trailer_chain`: the car with k trailers of (13.19), q = (x, y, theta_0, theta_1, ...,
///   theta_k), every angle in the world frame. The car body is at (x, y, theta_0) (origin at the
///   centre of its rear axle); trailer i is hitched at the axle centre p_{i-1} of the body in
///   front of it, so its own axle centre is p_i = p_{i-1} - d_i e(theta_i) with p_0 = (x, y),
///   e(a) = (cos a, sin a), and its body is at (p_i, theta_i).
/// - `planar_arm`: an open chain of n revolute joints with relative joint angles, q = (theta_1,
///   ..., theta_n) as in systems::TwoLinkArm and systems::PlanarArm: link i's frame has its origin
///   at joint i, P_1 = base, P_{i+1} = P_i + a_i e(phi_i), and its x axis at the absolute angle
///   phi_i = base_angle + theta_1 + ... + theta_i.
///
/// Each body is a Footprint given in its own frame. No FCL type appears here; the bodies are
/// checked against a World2D one by one (collision::PlanarValidityChecker).
///
/// Self-collision (a trailer hitting the car, two links crossing) is not modelled.

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

#include "kinoplan/collision/world.hpp"
#include "kinoplan/core/errors.hpp"
#include "kinoplan/core/topology.hpp"
#include "kinoplan/core/trig.hpp"

namespace kinoplan::collision {

/// How a Robot2D's bodies follow the configuration (see the file comment).
enum class Linkage { rigid, trailer_chain, planar_arm, translating };

/// The largest number of bodies of a Robot2D: a car with 32 trailers (systems::TrailerCar's
/// max_trailers) has 33.
inline constexpr int max_robot_bodies = 33;
/// The largest configuration_dim() of a Robot2D: 3 + 32 for the car with 32 trailers.
inline constexpr int max_robot_configuration_dim = 35;

/// A list of at most max_robot_bodies values, one per body, in fixed storage (no allocation).
template <class T>
class BodyList {
public:
  static constexpr int capacity = max_robot_bodies;

  std::size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  /// Sets the number of entries; throws kinoplan::invalid_argument beyond the capacity.
  void resize(std::size_t n) {
    if (n > static_cast<std::size_t>(capacity))
      check::fail("BodyList", "size must be at most " + std::to_string(capacity) + ", got " + std::to_string(n));
    size_ = n;
  }
  T& operator[](std::size_t i) { return items_[i]; }
  const T& operator[](std::size_t i) const { return items_[i]; }
  const T* begin() const { return items_.data(); }
  const T* end() const { return items_.data() + size_; }

private:
  std::array<T, static_cast<std::size_t>(capacity)> items_{};
  std::size_t size_ = 0;
};

/// The poses (x, y, angle) of a robot's bodies, body i at index i.
using Pose2DList = BodyList<Eigen::Vector3d>;
/// One motion bound per body (Robot2D::motion_bounds).
using MotionBounds = BodyList<double>;
/// A configuration of a Robot2D in fixed storage (at most max_robot_configuration_dim entries).
using RobotConfiguration =
    Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, max_robot_configuration_dim, 1>;

/// The straight segment of Robot2D::segment: q(s) = start + s delta, s in [0, 1], over the
/// robot's configuration_dim() leading coordinates; angle coordinates of delta are the short way
/// round, wrap_angle(qb_i - qa_i) in (-pi, pi]. (q(s) is not re-wrapped: the poses accept any
/// angle.)
struct RobotSegment {
  RobotConfiguration start;
  RobotConfiguration delta;
  RobotConfiguration at(double s) const { return start + s * delta; }
};

/// A planar robot: one or more Footprints placed by a linkage (see the file comment).
/// Copyable and immutable (copies share the bodies' geometry).
///
/// **Segment path and motion bound.** Between configurations qa and qb the robot follows
/// q(s) = qa + s delta (RobotSegment: linear, every angle the short way round). Its motion bound
/// M_i for body i bounds the speed |dz/ds| of every point z of body i along that path; since the
/// path is linear in s, every derivative below is constant along it, so between s_a < s_b no
/// point of body i moves farther than M_i (s_b - s_a) (distance <= path length), which is what
/// segment.hpp's certificate needs. r_i is body i's bounding radius about its own frame origin
/// (Footprint::bounding_radius), and a point of body i is z = o_i + R(alpha_i) b with |b| <= r_i,
/// o_i the frame origin and alpha_i the frame angle, so dz/ds = do_i/ds + alpha_i' J R(alpha_i) b
/// and |dz/ds| <= |do_i/ds| + r_i |alpha_i'| (J the rotation by +90 degrees, |J R b| = |b|):
///
/// - rigid: o = (x, y), alpha = theta: M = |dp| + r |dtheta|, dp = (dx, dy).
/// - translating: o = (x, y), alpha = 0: M = |dp|.
/// - trailer_chain: o_0 = p_0 = (x, y), alpha_0 = theta_0, and o_i = p_i = p_0 - sum_{j=1}^{i} d_j
///   e(theta_j), alpha_i = theta_i for trailer i, so |dp_i/ds| <= |dp_0| + sum_{j=1}^{i} d_j
///   |dtheta_j| (|e'| = 1) and
///       M_0 = |dp_0| + r_0 |dtheta_0|,   M_i = |dp_0| + sum_{j=1}^{i} d_j |dtheta_j| + r_i |dtheta_i|.
/// - planar_arm: o_i = P_i = base + sum_{j<i} a_j e(phi_j), alpha_i = phi_i, with
///   dphi_j = dtheta_1 + ... + dtheta_j (the change of the absolute angle of link j):
///       M_i = sum_{j<i} a_j |dphi_j| + r_i |dphi_i|.
///
/// The bound of the whole robot (motion_bound) is the largest M_i. Tests compare every bound with
/// the displacement of many points of the bodies along random segments (tests/cpp/test_robot2d.cpp).
class Robot2D {
public:
  /// One body at the pose q[0..2] = (x, y, theta).
  static Robot2D rigid(Footprint body);

  /// One body at the pose (q[0], q[1], 0): translation only, for configurations (x, y, ...)
  /// without an angle.
  static Robot2D translating(Footprint body);

  /// The car with k = trailers.size() trailers of (13.19) (systems::TrailerCar): `car` in the car
  /// frame (origin at the rear axle centre), `trailers[i]` in the frame of trailer i + 1 (origin at
  /// its axle centre, x axis along its heading), `hitch_lengths[i]` = d_{i+1} > 0 (as
  /// TrailerCarParameters::hitch_lengths). Throws kinoplan::invalid_argument ("Robot2D::trailer_chain:
  /// hitch_lengths ...") unless the sizes match, k <= 32 and every d_i is positive and finite.
  static Robot2D trailer_chain(Footprint car, std::vector<Footprint> trailers, std::vector<double> hitch_lengths);

  /// A planar arm of n = links.size() links (1 <= n <= 33), relative joint angles q = (theta_1,
  /// ..., theta_n) as in systems::PlanarArm: `links[i]` in the frame of link i + 1 (origin at its
  /// joint, x axis along the link), `link_lengths[i]` = a_{i+1} > 0 (joint i+1 to joint i+2; the
  /// last one, to the tip, enters no pose). `base` is joint 1's position and `base_angle` the angle
  /// of the x axis from which theta_1 is measured. Throws kinoplan::invalid_argument
  /// ("Robot2D::planar_arm: ...") unless the sizes match, 1 <= n <= 33, every a_i is positive and
  /// finite, and base and base_angle are finite.
  static Robot2D planar_arm(std::vector<Footprint> links, std::vector<double> link_lengths,
                            Eigen::Vector2d base = Eigen::Vector2d::Zero(), double base_angle = 0.0);

  Linkage linkage() const { return linkage_; }
  std::size_t body_count() const { return bodies_.size(); }
  /// Body i (0: the car of a trailer chain, the first link of an arm). Throws out of range.
  const Footprint& body(std::size_t i) const;
  const std::vector<Footprint>& bodies() const { return bodies_; }
  /// Hitch lengths d_1..d_k (trailer_chain) or link lengths a_1..a_n (planar_arm); empty for rigid.
  const std::vector<double>& lengths() const { return lengths_; }
  /// Joint 1's position (planar_arm); (0, 0) otherwise.
  const Eigen::Vector2d& base() const { return base_; }
  /// The angle from which theta_1 is measured (planar_arm); 0 otherwise.
  double base_angle() const { return base_angle_; }
  /// The number of leading configuration coordinates the robot reads: 3 (rigid), 2 (translating),
  /// 3 + k (trailer_chain), n (planar_arm). Further coordinates are ignored.
  int configuration_dim() const { return configuration_dim_; }
  /// True when configuration coordinate i (< configuration_dim()) is an angle: theta for rigid,
  /// theta_0..theta_k for trailer_chain, every joint angle for planar_arm, none for translating.
  bool is_angle(int i) const {
    if (linkage_ == Linkage::translating) return false;
    return linkage_ == Linkage::planar_arm || i >= 2;
  }
  /// The coordinates the robot reads, for error messages: "(x, y, theta)", "(x, y)", "(x, y, theta_0, ...,
  /// theta_k)" with k spelled out, "(theta_1, ..., theta_n)".
  std::string configuration_names() const;

  /// The pose (x, y, angle) of every body at configuration q (at least configuration_dim()
  /// coordinates; throws kinoplan::invalid_argument otherwise). No allocation; q is not checked
  /// for finiteness (World2D's queries are).
  void poses(const Eigen::Ref<const Eigen::VectorXd>& q, Pose2DList& out) const {
    if (q.size() < configuration_dim_) fail_short(q.size(), "Robot2D::poses");
    out.resize(body_count());
    switch (linkage_) {
      case Linkage::rigid:
        out[0] = Eigen::Vector3d(q(0), q(1), q(2));
        break;
      case Linkage::translating:
        out[0] = Eigen::Vector3d(q(0), q(1), 0.0);
        break;
      case Linkage::trailer_chain: {
        Eigen::Vector2d p(q(0), q(1));
        out[0] = Eigen::Vector3d(p.x(), p.y(), q(2));
        for (std::size_t i = 1; i < body_count(); ++i) {
          const double theta = q(static_cast<Eigen::Index>(2 + i));
          double s, c;
          math::sincos(theta, s, c);
          p -= lengths_[i - 1] * Eigen::Vector2d(c, s);  // p_i = p_{i-1} - d_i e(theta_i)
          out[i] = Eigen::Vector3d(p.x(), p.y(), theta);
        }
        break;
      }
      case Linkage::planar_arm: {
        Eigen::Vector2d joint = base_;
        double phi = base_angle_;
        for (std::size_t i = 0; i < body_count(); ++i) {
          phi += q(static_cast<Eigen::Index>(i));  // phi_i = base_angle + theta_1 + ... + theta_i
          out[i] = Eigen::Vector3d(joint.x(), joint.y(), phi);
          double s, c;
          math::sincos(phi, s, c);
          joint += lengths_[i] * Eigen::Vector2d(c, s);  // P_{i+1} = P_i + a_i e(phi_i)
        }
        break;
      }
    }
  }

  /// The straight segment from qa to qb (see the class comment). Both need at least
  /// configuration_dim() coordinates (throws otherwise).
  RobotSegment segment(const Eigen::Ref<const Eigen::VectorXd>& qa, const Eigen::Ref<const Eigen::VectorXd>& qb) const {
    if (qa.size() < configuration_dim_) fail_short(qa.size(), "Robot2D::segment");
    if (qb.size() < configuration_dim_) fail_short(qb.size(), "Robot2D::segment");
    RobotSegment seg{qa.head(configuration_dim_), qb.head(configuration_dim_) - qa.head(configuration_dim_)};
    for (int i = 0; i < configuration_dim_; ++i)
      if (is_angle(i)) seg.delta(i) = wrap_angle(seg.delta(i));
    return seg;
  }

  /// The poses at parameter s of a segment: poses(segment.at(s)).
  void poses(const RobotSegment& segment, double s, Pose2DList& out) const {
    const RobotConfiguration q = segment.at(s);
    poses(q, out);
  }

  /// M_i for every body i (the class comment derives them).
  void motion_bounds(const RobotSegment& seg, MotionBounds& out) const {
    out.resize(body_count());
    switch (linkage_) {
      case Linkage::rigid:
        out[0] = std::hypot(seg.delta(0), seg.delta(1)) + radii_[0] * std::abs(seg.delta(2));
        break;
      case Linkage::translating:
        out[0] = std::hypot(seg.delta(0), seg.delta(1));
        break;
      case Linkage::trailer_chain: {
        const double dp = std::hypot(seg.delta(0), seg.delta(1));
        out[0] = dp + radii_[0] * std::abs(seg.delta(2));
        double axle = dp;  // bound on |dp_i/ds|
        for (std::size_t i = 1; i < body_count(); ++i) {
          const double dtheta = std::abs(seg.delta(static_cast<Eigen::Index>(2 + i)));
          axle += lengths_[i - 1] * dtheta;
          out[i] = axle + radii_[i] * dtheta;
        }
        break;
      }
      case Linkage::planar_arm: {
        double joint = 0.0;  // bound on |dP_i/ds|
        double dphi = 0.0;   // dphi_i = dtheta_1 + ... + dtheta_i
        for (std::size_t i = 0; i < body_count(); ++i) {
          dphi += seg.delta(static_cast<Eigen::Index>(i));
          out[i] = joint + radii_[i] * std::abs(dphi);
          joint += lengths_[i] * std::abs(dphi);
        }
        break;
      }
    }
  }

  /// max_i M_i: no point of any body moves farther than this per unit of the segment parameter.
  double motion_bound(const RobotSegment& seg) const {
    MotionBounds bounds;
    motion_bounds(seg, bounds);
    double m = 0.0;
    for (const double b : bounds) m = std::max(m, b);
    return m;
  }
  /// motion_bound(segment(qa, qb)).
  double motion_bound(const Eigen::Ref<const Eigen::VectorXd>& qa, const Eigen::Ref<const Eigen::VectorXd>& qb) const {
    return motion_bound(segment(qa, qb));
  }

private:
  Robot2D() = default;
  [[noreturn]] void fail_short(Eigen::Index got, const char* where) const;
  void finish();  // radii_ and configuration_dim_ from the bodies

  Linkage linkage_ = Linkage::rigid;
  std::vector<Footprint> bodies_;
  std::vector<double> lengths_;
  std::vector<double> radii_;  // bounding radius of each body about its frame origin
  Eigen::Vector2d base_ = Eigen::Vector2d::Zero();
  double base_angle_ = 0.0;
  int configuration_dim_ = 3;
};

}  // namespace kinoplan::collision

// The natural robots of the systems (default_robot) live in their own header, which needs the
// system models; it is included here so that robot2d.hpp offers the whole Robot2D API.
#include "kinoplan/collision/default_robots.hpp"  // IWYU pragma: export
