// Robot2D: bodies placed by the kinematics of the trailer car (13.19) and of planar arms, checked
// against the models themselves (the no-side-slip constraint behind (13.19), PlanarArm's centres
// of mass, TwoLinkArm's potential energy), the motion bound against brute force, and the
// generalised PlanarValidityChecker against hand-computed contacts and a thin wall.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "kinoplan/collision/default_robots.hpp"
#include "kinoplan/collision/robot2d.hpp"
#include "kinoplan/collision/validity.hpp"
#include "kinoplan/core/errors.hpp"
#include "kinoplan/sim/integrators.hpp"
#include "kinoplan/sim/simulate.hpp"
#include "kinoplan/systems/integrator_chain.hpp"
#include "kinoplan/systems/lagrangian.hpp"
#include "kinoplan/systems/unicycle.hpp"
#include "kinoplan/systems/wheeled.hpp"

using kinoplan::collision::Footprint;
using kinoplan::collision::Linkage;
using kinoplan::collision::MotionBounds;
using kinoplan::collision::PlanarValidityChecker;
using kinoplan::collision::Pose2DList;
using kinoplan::collision::Robot2D;
using kinoplan::collision::RobotSegment;
using kinoplan::collision::World2D;
using V2 = Eigen::Vector2d;
using V3 = Eigen::Vector3d;
using Catch::Matchers::Contains;

namespace {

V2 e(double angle) { return {std::cos(angle), std::sin(angle)}; }
double cross(const V2& a, const V2& b) { return a.x() * b.y() - a.y() * b.x(); }

// World position of a body-frame point b of a body at pose (x, y, angle).
V2 place(const V3& pose, const V2& b) {
  const double c = std::cos(pose(2)), s = std::sin(pose(2));
  return {pose(0) + c * b.x() - s * b.y(), pose(1) + s * b.x() + c * b.y()};
}

// Points of a footprint in its own frame: the outline (vertices, points along the edges or the
// circle) and a grid of interior points. Enough to see any violation of a motion bound, which is
// attained on the outline (the farthest point from the frame origin).
std::vector<V2> sample_points(const Footprint& body) {
  std::vector<V2> outline;
  const auto& shape = body.shape();
  if (const auto* circle = std::get_if<kinoplan::collision::Circle>(&shape)) {
    for (int k = 0; k < 64; ++k) outline.push_back(circle->center() + circle->radius() * e(2 * kinoplan::pi * k / 64));
    outline.push_back(circle->center());
    return outline;
  }
  std::vector<V2> vertices;
  if (const auto* box = std::get_if<kinoplan::collision::OrientedBox>(&shape)) {
    vertices = box->corners();
  } else {
    vertices = std::get<kinoplan::collision::Polygon>(shape).vertices();
  }
  std::vector<V2> points;
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    const V2& a = vertices[i];
    const V2& b = vertices[(i + 1) % vertices.size()];
    for (int k = 0; k < 8; ++k) points.push_back(a + (k / 8.0) * (b - a));
  }
  // Interior: points between the first vertex and the others (a fan; inside for convex shapes,
  // and points outside a non-convex one do not matter: every point of the plane rigidly attached
  // to the body obeys the same bound if its distance to the origin is at most r).
  for (std::size_t i = 1; i < vertices.size(); ++i)
    for (int k = 1; k < 4; ++k) points.push_back(vertices[0] + (k / 4.0) * (vertices[i] - vertices[0]));
  return points;
}

// Brute force: along the segment, no point of body i travels farther than M_i per unit of s,
// neither in total path length (fine polyline, a lower bound of the arc length) nor between any
// two parameters. Returns the largest ratio (path length of a point) / M_i seen, for tightness
// checks.
double check_motion_bound(const Robot2D& robot, const RobotSegment& seg) {
  MotionBounds bounds;
  robot.motion_bounds(seg, bounds);
  REQUIRE(bounds.size() == robot.body_count());
  CHECK(robot.motion_bound(seg) == *std::max_element(bounds.begin(), bounds.end()));
  constexpr int steps = 2000;
  std::vector<Pose2DList> poses(steps + 1);
  for (int k = 0; k <= steps; ++k) robot.poses(seg, static_cast<double>(k) / steps, poses[static_cast<std::size_t>(k)]);
  double tightest = 0.0;
  for (std::size_t i = 0; i < robot.body_count(); ++i) {
    const double bound = bounds[i];
    const double slack = 1e-12 * (1.0 + bound);  // rounding of the poses and of the bound
    for (const V2& b : sample_points(robot.body(i))) {
      double length = 0.0;
      V2 previous = place(poses[0][i], b);
      for (int k = 1; k <= steps; ++k) {
        const V2 z = place(poses[static_cast<std::size_t>(k)][i], b);
        length += (z - previous).norm();
        previous = z;
      }
      CHECK(length <= bound + slack);
      if (bound > 0) tightest = std::max(tightest, length / bound);
      // Sub-intervals [s_a, s_b]: displacement <= M_i (s_b - s_a).
      for (int k = 0; k + 137 <= steps; k += 173) {
        const double ds = 137.0 / steps;
        const double moved = (place(poses[static_cast<std::size_t>(k + 137)][i], b) -
                              place(poses[static_cast<std::size_t>(k)][i], b)).norm();
        CHECK(moved <= bound * ds + slack);
      }
    }
  }
  return tightest;
}

Eigen::VectorXd random_configuration(std::mt19937& rng, const Robot2D& robot) {
  std::uniform_real_distribution<double> position(-3.0, 3.0), angle(-kinoplan::pi, kinoplan::pi);
  Eigen::VectorXd q(robot.configuration_dim());
  for (int i = 0; i < q.size(); ++i) q(i) = robot.is_angle(i) ? angle(rng) : position(rng);
  return q;
}

Robot2D test_trailer_robot() {
  // A car box off its axle, a polygon trailer, a disc off centre, and a box: every kind of shape.
  return Robot2D::trailer_chain(
      Footprint(kinoplan::collision::OrientedBox(V2(0.7, 0.0), V2(1.6, 0.8))),
      {Footprint::polygon({V2(-0.5, -0.3), V2(0.4, -0.3), V2(0.6, 0.0), V2(0.4, 0.3), V2(-0.5, 0.3)}),
       Footprint(kinoplan::collision::Circle(V2(-0.2, 0.1), 0.35)), Footprint::box(V2(0.9, 0.5))},
      {1.2, 0.8, 1.5});
}

Robot2D test_arm_robot() {
  std::vector<Footprint> links;
  const std::vector<double> lengths{1.0, 0.7, 0.9, 0.5};
  for (const double a : lengths) links.emplace_back(kinoplan::collision::OrientedBox(V2(0.5 * a, 0.0), V2(a, 0.1)));
  return Robot2D::planar_arm(links, lengths, V2(0.3, -0.2), 0.4);
}

}  // namespace

TEST_CASE("Trailer bodies follow the trailer car without side slip", "[robot2d]") {
  kinoplan::systems::TrailerCarParameters p;
  p.wheelbase = 1.0;
  p.max_steer = 0.6;
  p.hitch_lengths = {1.0, 0.7, 1.3};
  const kinoplan::systems::TrailerCar car(p);
  const Robot2D robot = kinoplan::collision::default_robot(car);
  REQUIRE(robot.linkage() == Linkage::trailer_chain);
  REQUIRE(robot.body_count() == 4u);
  REQUIRE(robot.configuration_dim() == 6);

  // Forward with changing steering, then backward: the hitch angles become large.
  kinoplan::ActionTrajectory<2> actions;
  actions.append(Eigen::Vector2d(1.0, 0.5), 3.0);
  actions.append(Eigen::Vector2d(0.8, -0.6), 4.0);
  actions.append(Eigen::Vector2d(-0.7, 0.3), 3.0);
  kinoplan::RK4 rk4;
  const double h = 1e-3;
  kinoplan::systems::TrailerCar::State x0(6);
  x0 << 0.5, -1.0, 0.3, 0.3, 0.3, 0.3;
  const auto trajectory = kinoplan::simulate(car, x0, actions, rk4, h);
  const auto& times = trajectory.times();
  const auto& states = trajectory.states();
  REQUIRE(states.size() > 9000);

  std::vector<Pose2DList> poses(states.size());
  for (std::size_t k = 0; k < states.size(); ++k) robot.poses(states[k], poses[k]);

  double largest_hitch = 0.0;
  int checked = 0, moving = 0;
  for (std::size_t k = 1; k + 1 < states.size(); ++k) {
    // Central differences only inside one action segment (the speed jumps between segments).
    if (std::abs((times[k + 1] - times[k]) - (times[k] - times[k - 1])) > 1e-12) continue;
    if (trajectory.actions()[k - 1] != trajectory.actions()[k + 1]) continue;
    const double dt = times[k + 1] - times[k - 1];
    const auto& x = states[k];
    const double s = trajectory.actions()[k](0);
    double cosines = 1.0;  // prod_{j <= i} cos(theta_{j-1} - theta_j): the speed of axle i over s
    for (int i = 1; i <= 3; ++i) {
      const V3& pose = poses[k][i];
      // The pose angle is the state's trailer angle, the axle d_i behind the hitch point.
      CHECK(pose(2) == x(2 + i));
      CHECK((poses[k][i - 1].head<2>() - pose.head<2>()).norm() == Approx(p.hitch_lengths[static_cast<std::size_t>(i - 1)]).epsilon(1e-13));
      const V2 velocity = (poses[k + 1][i].head<2>() - poses[k - 1][i].head<2>()) / dt;
      // No side slip: the axle centre moves along the trailer's heading.
      CHECK(std::abs(cross(e(x(2 + i)), velocity)) <= 1e-5);
      // And at the speed (13.19) implies: s prod cos of the hitch angles, signed along e(theta_i).
      cosines *= std::cos(x(1 + i) - x(2 + i));
      CHECK(velocity.dot(e(x(2 + i))) == Approx(s * cosines).epsilon(0.0).margin(1e-5));
      largest_hitch = std::max(largest_hitch, std::abs(kinoplan::wrap_angle(x(1 + i) - x(2 + i))));
      if (velocity.norm() > 0.1) ++moving;
    }
    // The car's own origin moves along theta_0 at speed s.
    const V2 car_velocity = (poses[k + 1][0].head<2>() - poses[k - 1][0].head<2>()) / dt;
    CHECK((car_velocity - s * e(x(2))).norm() <= 1e-5);
    ++checked;
  }
  CHECK(checked > 9000);
  CHECK(largest_hitch > 0.3);  // the trailers really swung relative to each other
  CHECK(moving > 2 * checked);  // and moved (3 trailers per sample): the slip check is not vacuous
}

TEST_CASE("Arm link frames match PlanarArm and TwoLinkArm kinematics", "[robot2d]") {
  kinoplan::systems::PlanarArmParameters p;
  p.link_lengths = {1.0, 0.7, 0.9, 0.5};
  p.com_distances = {0.4, 0.35, 0.6, 0.1};
  p.masses = {1.0, 1.0, 1.0, 1.0};
  p.inertias = {0.1, 0.1, 0.1, 0.1};
  const kinoplan::systems::PlanarArm arm(p);
  const Robot2D robot = kinoplan::collision::default_robot(arm);
  REQUIRE(robot.linkage() == Linkage::planar_arm);
  REQUIRE(robot.configuration_dim() == 4);
  // The shifted, rotated copy: every frame moves by the base's rigid motion.
  const V2 base(0.3, -0.2);
  const double base_angle = 0.4;
  const Robot2D moved = Robot2D::planar_arm(robot.bodies(), p.link_lengths, base, base_angle);
  CHECK(moved.base() == base);
  CHECK(moved.base_angle() == base_angle);

  std::mt19937 rng(7);
  std::uniform_real_distribution<double> angle(-4.0, 4.0);
  for (int trial = 0; trial < 200; ++trial) {
    kinoplan::systems::PlanarArm::Configuration q(4);
    for (int i = 0; i < 4; ++i) q(i) = angle(rng);
    Pose2DList poses, moved_poses;
    robot.poses(q, poses);
    moved.poses(q, moved_poses);
    REQUIRE(poses.size() == 4u);
    for (int i = 0; i < 4; ++i) {
      // c_i = P_i + l_i e(phi_i) from the link frame; the model's own forward kinematics.
      const V2 com = place(poses[i], V2(p.com_distances[static_cast<std::size_t>(i)], 0.0));
      const V2 expected = arm.center_of_mass(q, i);
      CHECK((com - expected).norm() <= 1e-12);
      // phi_i = theta_1 + ... + theta_i.
      CHECK(poses[i](2) == Approx(q.head(i + 1).sum()).epsilon(0.0).margin(1e-14));  // sums of |q| <= 16: rounding ~1e-15
      const V2 moved_com = place(moved_poses[i], V2(p.com_distances[static_cast<std::size_t>(i)], 0.0));
      const Eigen::Matrix2d rotation = Eigen::Rotation2Dd(base_angle).toRotationMatrix();
      CHECK((moved_com - (base + rotation * expected)).norm() <= 1e-12);
    }
    // The tip of the default links lies at P_n + a_n e(phi_n): the last box's far end.
    const V2 tip = place(poses[3], V2(p.link_lengths[3], 0.0));
    V2 tip_expected = V2::Zero();
    double phi = 0.0;
    for (int i = 0; i < 4; ++i) {
      phi += q(i);
      tip_expected += p.link_lengths[static_cast<std::size_t>(i)] * e(phi);
    }
    CHECK((tip - tip_expected).norm() <= 1e-12);
  }

  // TwoLinkArm: V = g (m1 c1_y + m2 c2_y), with c_i from the robot's link frames.
  kinoplan::systems::TwoLinkArmParameters tp;
  tp.d1 = 1.3;
  tp.l1 = 0.5;
  tp.l2 = 0.45;
  tp.m1 = 2.0;
  tp.m2 = 1.5;
  const kinoplan::systems::TwoLinkArm two(tp);
  const Robot2D two_robot = kinoplan::collision::default_robot(two);
  REQUIRE(two_robot.lengths() == std::vector<double>{1.3, 0.9});  // link 2 of length 2 l2
  for (int trial = 0; trial < 100; ++trial) {
    const Eigen::Vector4d x(angle(rng), angle(rng), 0.0, 0.0);
    Pose2DList poses;
    two_robot.poses(two.configuration(x), poses);
    const V2 c1 = place(poses[0], V2(tp.l1, 0.0));
    const V2 c2 = place(poses[1], V2(tp.l2, 0.0));
    CHECK(tp.gravity * (tp.m1 * c1.y() + tp.m2 * c2.y()) == Approx(two.potential_energy(x)).epsilon(0.0).margin(1e-12));
    // Joint 2 at d1 e(theta1), and link 2's angle theta1 + theta2.
    CHECK((poses[1].head<2>() - tp.d1 * e(x(0))).norm() <= 1e-12);
    CHECK(std::cos(poses[1](2) - (x(0) + x(1))) == Approx(1.0).epsilon(1e-14));
  }
}

TEST_CASE("The motion bound holds for every point of every body along random segments", "[robot2d]") {
  std::mt19937 rng(11);
  const std::vector<Robot2D> robots{
      Robot2D::rigid(Footprint::polygon({V2(-0.4, -0.2), V2(1.1, -0.3), V2(0.2, 0.1), V2(0.9, 0.6), V2(-0.5, 0.4)})),
      Robot2D::translating(Footprint::box(V2(1.0, 0.4))), test_trailer_robot(), test_arm_robot()};
  for (const Robot2D& robot : robots) {
    for (int trial = 0; trial < 12; ++trial) {
      const Eigen::VectorXd qa = random_configuration(rng, robot), qb = random_configuration(rng, robot);
      const RobotSegment seg = robot.segment(qa, qb);
      // Linear, every angle the short way round.
      for (int i = 0; i < robot.configuration_dim(); ++i) {
        if (robot.is_angle(i)) {
          CHECK(std::abs(seg.delta(i)) <= kinoplan::pi);
          CHECK(std::cos(qa(i) + seg.delta(i) - qb(i)) == Approx(1.0).epsilon(1e-14));
        } else {
          CHECK(seg.delta(i) == qb(i) - qa(i));
        }
      }
      check_motion_bound(robot, seg);
    }
  }

  // Tightness where the bound is exact: a pure translation moves every point by |dp|, and a pure
  // rotation of a rigid body moves its farthest point along an arc of length r |dtheta|.
  const Robot2D box = Robot2D::rigid(Footprint::box(V2(2.0, 1.0)));
  const RobotSegment shift = box.segment(V3(0, 0, 0.3), V3(3, 4, 0.3));
  CHECK(box.motion_bound(shift) == Approx(5.0).epsilon(1e-15));
  CHECK(check_motion_bound(box, shift) == Approx(1.0).epsilon(1e-12));
  const RobotSegment turn = box.segment(V3(1, 1, 3.0), V3(1, 1, -3.0));  // the short way: 2 pi - 6
  CHECK(turn.delta(2) == Approx(2 * kinoplan::pi - 6.0).epsilon(1e-14));
  CHECK(box.motion_bound(turn) == Approx(std::sqrt(1.25) * (2 * kinoplan::pi - 6.0)).epsilon(1e-14));
  CHECK(check_motion_bound(box, turn) == Approx(1.0).epsilon(1e-6));
  // A trailer chain translated rigidly (no angle changes): every body moves exactly |dp|.
  const Robot2D train = test_trailer_robot();
  Eigen::VectorXd qa(6), qb(6);
  qa << 0, 0, 0.1, 0.2, -0.3, 0.4;
  qb << 1, -2, 0.1, 0.2, -0.3, 0.4;
  MotionBounds bounds;
  train.motion_bounds(train.segment(qa, qb), bounds);
  for (int i = 0; i < 4; ++i) CHECK(bounds[i] == Approx(std::sqrt(5.0)).epsilon(1e-15));
  CHECK(check_motion_bound(train, train.segment(qa, qb)) == Approx(1.0).epsilon(1e-12));
  // The last arm link, all joints but the first frozen, turning about the base: the far corner of
  // the straightened arm moves on an arc of radius sqrt(sum(a)^2 + w^2/4), what M_n gives.
  const Robot2D arm = test_arm_robot();
  const Eigen::Vector4d straight_a(0.0, 0.0, 0.0, 0.0), straight_b(1.0, 0.0, 0.0, 0.0);
  MotionBounds arm_bounds;
  arm.motion_bounds(arm.segment(straight_a, straight_b), arm_bounds);
  CHECK(arm_bounds[3] == Approx(1.0 + 0.7 + 0.9 + std::hypot(0.5, 0.05)).epsilon(1e-14));
  // Here the bound is nearly attained (link 1 turns rigidly about the base; the far corner of
  // link 4 travels 3.1004 of M_4 = 3.1025), and never exceeded.
  const double ratio = check_motion_bound(arm, arm.segment(straight_a, straight_b));
  CHECK(ratio <= 1.0);
  CHECK(ratio > 0.99);
}

TEST_CASE("Trailer bodies and arm links collide with hand-placed obstacles", "[robot2d][validity]") {
  // Car box 1 x 0.5 centred on its axle; one trailer box 1 x 0.6 on its axle, hitch 2.
  const Robot2D train = Robot2D::trailer_chain(Footprint::box(V2(1.0, 0.5)), {Footprint::box(V2(1.0, 0.6))}, {2.0});
  kinoplan::systems::TrailerCarParameters p;
  p.hitch_lengths = {2.0};
  const kinoplan::systems::TrailerCar car(p);
  // theta_1 = pi/2: the trailer axle at (0, 0) - 2 e(pi/2) = (0, -2); the trailer spans
  // x in [-0.3, 0.3], y in [-2.5, -1.5].
  kinoplan::systems::TrailerCar::State x(4);
  x << 0.0, 0.0, 0.0, kinoplan::pi / 2;
  {
    World2D world;
    world.add_circle(V2(0.5, -2.0), 0.15);  // 0.2 from the trailer's side: clearance 0.05
    const PlanarValidityChecker<kinoplan::systems::TrailerCar> checker(world, train, car, 0.01);
    CHECK(checker.is_valid(x));
    CHECK(checker.clearance(x) == Approx(0.05).epsilon(0.0).margin(1e-8));
    Pose2DList poses;
    checker.poses(x, poses);
    CHECK((poses[1] - V3(0.0, -2.0, kinoplan::pi / 2)).norm() <= 1e-15);
  }
  {
    World2D world;
    world.add_circle(V2(0.4, -2.0), 0.15);  // reaches x = 0.25 < 0.3: overlaps the trailer only
    const PlanarValidityChecker<kinoplan::systems::TrailerCar> checker(world, train, car, 0.01);
    CHECK_FALSE(checker.is_valid(x));
    CHECK(checker.clearance(x) == 0.0);
    // The car alone (the old rigid checker) sees nothing: the car is 1.75 - 0.15 away.
    const PlanarValidityChecker<kinoplan::systems::TrailerCar> car_only(world, Footprint::box(V2(1.0, 0.5)), car, 0.01);
    CHECK(car_only.is_valid(x));
    CHECK(car_only.clearance(x) == Approx(2.0 - 0.25 - 0.15).epsilon(0.0).margin(1e-8));  // the disc is above the box
  }

  // A translating box 1 x 0.5 on a double integrator in the plane, x = (x, y, x', y'): never
  // rotated, whatever the state.
  {
    using Chain = kinoplan::systems::IntegratorChain<>;
    World2D world;
    world.add_circle(V2(2.7, 1.0), 0.1);  // 0.2 right of the box's side at x = 2.5: clearance 0.1
    const PlanarValidityChecker<Chain> checker(world, Robot2D::translating(Footprint::box(V2(1.0, 0.5))), Chain(2, 2),
                                               0.01);
    Eigen::VectorXd state(4);
    state << 2.0, 1.0, 5.0, -3.0;
    CHECK(checker.is_valid(state));
    CHECK(checker.clearance(state) == Approx(0.1).epsilon(0.0).margin(1e-8));
    state(0) = 2.15;  // the side at x = 2.65 passes the disc's left edge at 2.6
    CHECK_FALSE(checker.is_valid(state));
    CHECK(checker.pose(state) == V3(2.15, 1.0, 0.0));
  }

  // Two unit links 0.1 wide. q = (pi/2, -pi/2): link 1 up the y axis to (0, 1), link 2 from
  // (0, 1) to (1, 1), spanning y in [0.95, 1.05].
  const kinoplan::systems::TwoLinkArm two({1.0, 0.5, 0.5});
  const Robot2D arm = Robot2D::planar_arm({Footprint(kinoplan::collision::OrientedBox(V2(0.5, 0.0), V2(1.0, 0.1))),
                                           Footprint(kinoplan::collision::OrientedBox(V2(0.5, 0.0), V2(1.0, 0.1)))},
                                          {1.0, 1.0});
  const Eigen::Vector4d bent(kinoplan::pi / 2, -kinoplan::pi / 2, 0.0, 0.0);
  {
    World2D world;
    world.add_circle(V2(0.5, 1.2), 0.1);  // 0.15 above link 2's centre line - 0.05: clearance 0.05
    const PlanarValidityChecker<kinoplan::systems::TwoLinkArm> checker(world, arm, two, 0.01);
    CHECK(checker.is_valid(bent));
    CHECK(checker.clearance(bent) == Approx(0.05).epsilon(0.0).margin(1e-8));
  }
  {
    World2D world;
    world.add_circle(V2(0.5, 1.12), 0.1);  // 0.07 from link 2's top edge < 0.1
    const PlanarValidityChecker<kinoplan::systems::TwoLinkArm> checker(world, arm, two, 0.01);
    CHECK_FALSE(checker.is_valid(bent));
    // Stretched along x instead: link 2 spans x in [1, 2], y in [-0.05, 0.05]; the disc is far.
    CHECK(checker.is_valid(Eigen::Vector4d(0.0, 0.0, 0.0, 0.0)));
    CHECK(checker.clearance(Eigen::Vector4d(0.0, 0.0, 0.0, 0.0)) == Approx(1.12 - 0.05 - 0.1).epsilon(0.0).margin(1e-8));
  }
  {
    World2D world;
    world.add_circle(V2(1.5, 0.12), 0.1);  // stretched arm: 0.07 above link 2's top edge: contact
    const PlanarValidityChecker<kinoplan::systems::TwoLinkArm> checker(world, arm, two, 0.01);
    CHECK_FALSE(checker.is_valid(Eigen::Vector4d(0.0, 0.0, 0.0, 0.0)));
    CHECK(checker.is_valid(bent));  // link 2 at y ~ 1, link 1 at x ~ 0: both far
  }
}

TEST_CASE("A trailer swinging through a thin wall is caught by segment checking", "[robot2d][validity]") {
  // The car stands still (box 1 x 0.5 on its axle); the trailer (box 1 x 0.6, hitch 2) swings from
  // theta_1 = alpha - 0.6 to alpha + 0.6 about the hitch at the origin. A wall 0.01 thick along the
  // ray at angle pi + alpha, from 1 to 3 away from the hitch, lies across its sweep.
  const Robot2D train = Robot2D::trailer_chain(Footprint::box(V2(1.0, 0.5)), {Footprint::box(V2(1.0, 0.6))}, {2.0});
  kinoplan::systems::TrailerCarParameters p;
  p.hitch_lengths = {2.0};
  const kinoplan::systems::TrailerCar car(p);
  const double tolerance = 0.005;
  for (int k = 0; k <= 20; ++k) {
    const double alpha = -0.5 + 0.05 * k + 0.00123;  // off the bisection midpoints' lucky spots
    World2D world;
    world.add_box(-2.0 * e(alpha), V2(2.0, 0.01), alpha);
    const PlanarValidityChecker<kinoplan::systems::TrailerCar> checker(world, train, car, tolerance);
    kinoplan::systems::TrailerCar::State a(4), b(4);
    a << 0.0, 0.0, 0.0, alpha - 0.6;
    b << 0.0, 0.0, 0.0, alpha + 0.6;
    // Endpoints: the trailer (bounding radius 0.583) is 2 sin 0.6 = 1.13 from the wall's line.
    REQUIRE(checker.is_valid(a));
    REQUIRE(checker.is_valid(b));
    CHECK_FALSE(checker.segment_valid(a, b));
    CHECK_FALSE(checker.segment_valid(b, a));
    // The car body alone never comes near the wall.
    const PlanarValidityChecker<kinoplan::systems::TrailerCar> car_only(world, Footprint::box(V2(1.0, 0.5)), car,
                                                                       tolerance);
    CHECK(car_only.segment_valid(a, b));
    // The same swing as a two-sample trajectory: the first invalid time is where the trailer
    // first touches the wall. Brute force: the first of 20001 parameters where a body collides.
    kinoplan::StateTrajectory<Eigen::Dynamic, 2> trajectory;
    trajectory.push_back(0.0, a, V2::Zero());
    trajectory.push_back(1.0, b, V2::Zero());
    const auto result = checker.trajectory_valid(trajectory);
    REQUIRE_FALSE(result.valid);
    double first = 2.0;
    for (int j = 0; j <= 20000; ++j) {
      const double s = j / 20000.0;
      kinoplan::systems::TrailerCar::State xs = a;
      xs(3) = alpha - 0.6 + 1.2 * s;
      if (!checker.is_valid(xs)) {
        first = s;
        break;
      }
    }
    REQUIRE(first < 1.0);
    // Reported time in [t*, t* + one accepted piece]: a piece of motion <= tolerance, and the
    // trailer's bound is M = 2 * 1.2 + 0.583 * 1.2 per unit of s.
    const double per_unit = (2.0 + std::hypot(0.5, 0.3)) * 1.2;
    CHECK(result.first_invalid_time >= first - 1.0 / 20000 - 1e-12);
    CHECK(result.first_invalid_time <= first + tolerance / per_unit + 1e-9);
  }
}

TEST_CASE("Robot2D and the checker reject bad input naming the field", "[robot2d]") {
  const Footprint box = Footprint::box(V2(1.0, 0.5));
  CHECK_THROWS_AS(Robot2D::trailer_chain(box, {box, box}, {1.0}), kinoplan::invalid_argument);
  CHECK_THROWS_WITH(Robot2D::trailer_chain(box, {box, box}, {1.0}), Contains("hitch_lengths has 1 entries"));
  CHECK_THROWS_WITH(Robot2D::trailer_chain(box, {box}, {-1.0}), Contains("hitch_lengths[0]"));
  CHECK_THROWS_WITH(Robot2D::trailer_chain(box, std::vector<Footprint>(33, box), std::vector<double>(33, 1.0)),
                    Contains("at most 32"));
  CHECK_THROWS_WITH(Robot2D::planar_arm({}, {}), Contains("links must have between 1 and 33"));
  CHECK_THROWS_WITH(Robot2D::planar_arm({box}, {1.0, 2.0}), Contains("link_lengths has 2 entries"));
  CHECK_THROWS_WITH(Robot2D::planar_arm({box, box}, {1.0, 0.0}), Contains("link_lengths[1]"));
  CHECK_THROWS_WITH(Robot2D::planar_arm({box}, {1.0}, V2(std::nan(""), 0.0)), Contains("base"));
  CHECK_THROWS_WITH(Robot2D::planar_arm({box}, {1.0}, V2::Zero(), INFINITY), Contains("base_angle"));
  const Robot2D train = Robot2D::trailer_chain(box, {box, box}, {1.0, 1.0});
  CHECK(train.configuration_dim() == 5);
  CHECK_THROWS_WITH(train.body(2 + 1), Contains("out of range"));
  Pose2DList poses;
  CHECK_THROWS_WITH(train.poses(V3(0, 0, 0), poses), Contains("expected at least 5 (x, y, theta_0, ..., theta_2)"));
  // A fixed-size configuration too short for the robot is refused at construction...
  World2D world;
  const Robot2D arm = Robot2D::planar_arm({box, box, box, box}, {1, 1, 1, 1});
  CHECK_THROWS_WITH(PlanarValidityChecker<kinoplan::systems::Unicycle>(world, arm, kinoplan::systems::Unicycle(), 0.1),
                    Contains("expected at least 4 (theta_1, ..., theta_4)"));
  // ... a dynamic one at the first query.
  kinoplan::systems::TrailerCarParameters p;
  p.hitch_lengths = {1.0};
  const PlanarValidityChecker<kinoplan::systems::TrailerCar> checker(world, train, kinoplan::systems::TrailerCar(p),
                                                                     0.1);
  CHECK_THROWS_WITH(checker.is_valid(Eigen::Vector4d::Zero()), Contains("expected at least 5"));
}

TEST_CASE("Default robots take their sizes from the system parameters", "[robot2d]") {
  using kinoplan::collision::default_robot;
  kinoplan::systems::SimpleCarParameters cp;
  cp.wheelbase = 2.0;
  const Robot2D car = default_robot(kinoplan::systems::SimpleCar(cp));
  REQUIRE(car.linkage() == Linkage::rigid);
  // Box x in [0, 3], |y| <= 0.8: the farthest point is a front corner.
  CHECK(car.body(0).bounding_radius() == Approx(std::hypot(3.0, 0.8)).epsilon(1e-15));
  World2D world;
  world.add_circle(V2(3.1, 0.0), 0.05);  // 0.05 ahead of the bumper
  world.add_circle(V2(-0.1, 0.0), 0.05);  // 0.05 behind the rear axle, where the box starts
  CHECK(world.clearance(car.body(0), V3::Zero()) == Approx(0.05).epsilon(0.0).margin(1e-8));
  kinoplan::systems::DifferentialDriveParameters dp;
  dp.axle_length = 0.5;
  const Robot2D drive = default_robot(kinoplan::systems::DifferentialDrive(dp));
  CHECK(drive.body(0).bounding_radius() == Approx(0.3).epsilon(1e-15));
  CHECK(default_robot(kinoplan::systems::Unicycle()).body(0).bounding_radius() == Approx(0.25).epsilon(1e-15));
  kinoplan::systems::TrailerCarParameters tp;
  tp.wheelbase = 1.0;
  tp.hitch_lengths = {1.0, 2.0};
  const Robot2D train = default_robot(kinoplan::systems::TrailerCar(tp));
  CHECK(train.body_count() == 3u);
  CHECK(train.lengths() == tp.hitch_lengths);
  CHECK(train.body(2).bounding_radius() == Approx(std::hypot(0.6, 0.4)).epsilon(1e-15));  // 1.2 x 0.8 box
  const Robot2D fixed = default_robot(kinoplan::systems::BasicTrailerCar<2>(tp));
  CHECK(fixed.configuration_dim() == 5);
}
