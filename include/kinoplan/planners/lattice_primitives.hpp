#pragma once
/// \file lattice_primitives.hpp
/// The planner "lattice-primitives" of `plan`: a scenario's simple car (13.15) planned on a
/// motion-primitive lattice (Section 14.2.3; primitives.hpp, primitive_lattice.hpp) over its world
/// rasterised into an occupancy grid, the plan turned into the car's action trajectory and
/// re-simulated and re-checked against the polygonal world like every other plan (Section
/// 14.3.4, step 5).
///
/// - The lattice's frame is the start's: the grid is rasterised in the frame of x_I (origin at
///   its rear-axle point, x axis along its heading), so that x_I is exactly a lattice state (the
///   centre of a cell, heading 0). The world's obstacles and four walls around the sample bounds'
///   (x, y) rectangle are rasterised conservatively (a cell is occupied when its square meets one),
///   so a lattice motion is free in the world and its footprint stays inside the bounds (stricter
///   than the checker, which bounds the reference point only).
/// - The primitives: PrimitiveSet::generate with K = lattice_headings, the cell side r, the car's
///   turning radius rho = L / tan(phi_max), and backward primitives (cost factor
///   lattice_reverse_cost) for Reeds-Shepp and continuous speeds; Dubins speeds drive forward only.
///   Short primitives (about max(3 r, rho 2 pi / K) long: straight and one heading step) join the
///   long ones, for shuffling in tight spaces. The tricycle has no curve family here and is
///   refused.
/// - The goal: the lattice state nearest the centre of X_G. r = lattice_resolution, or by default
///   the smaller (x, y) tolerance of a box goal (half the radius of a ball), at most rho / 8 (the
///   primitives are about 8 cells long: rho / 4 left the bug trap's car, rho = 1.46 m, no room to
///   turn about with 2.9 m primitives) and at
///   least what keeps the grid within 4 million cells: a lattice point is within r / sqrt(2) of
///   any point, so the goal's lattice state lies in X_G. When it does not (a small heading
///   tolerance, a ball with a large heading weight), r is halved or K doubled, up to
///   max_refinements times, before any search. A box goal's heading tolerance makes the goal
///   the set of lattice states at that cell with headings within it (bug_trap's goal has any
///   heading).
/// - The search: weighted A* (lattice_weight) with analytic expansion, or ARA* with
///   lattice_anytime; when the lattice is exhausted without a plan, r is halved (up to
///   max_refinements times, Section 14.4.2's "resolution issues") while the time limit allows and
///   the grid stays within 16 million cells.
/// - The plan: each primitive's curve (and the final analytic curve) held with u = (gear v,
///   +-phi_max or 0) for length / v (CarSteering::maneuver), so the cost is the duration.
///
/// PlanResult::stats: iterations = nodes = states expanded; PlanResult::tree is empty (the lattice
/// is implicit). Deterministic.

#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "kinoplan/collision/occupancy.hpp"
#include "kinoplan/collision/shapes.hpp"
#include "kinoplan/core/errors.hpp"
#include "kinoplan/core/goal.hpp"
#include "kinoplan/curves/path.hpp"
#include "kinoplan/planners/common.hpp"
#include "kinoplan/planners/primitive_lattice.hpp"
#include "kinoplan/planners/primitives.hpp"
#include "kinoplan/planners/rdt.hpp"
#include "kinoplan/planners/steering.hpp"
#include "kinoplan/planners/verify.hpp"
#include "kinoplan/systems/wheeled.hpp"

namespace kinoplan::planners {
namespace detail {

/// A checker that exposes the world and robot of a planar scenario (PlanarValidityChecker).
template <class Checker>
concept PlanarWorldChecker = requires(const Checker& c) {
  c.world().obstacles();
  c.robot().body_count();
  c.robot().linkage();
};

/// The world's obstacles and four walls around the rectangle [lower, upper] of the plane, each
/// wall `thickness` thick and overlapping its neighbours at the corners.
inline std::vector<collision::Shape2D> obstacles_and_walls(const std::vector<collision::Shape2D>& obstacles,
                                                           const Eigen::Vector2d& lower, const Eigen::Vector2d& upper,
                                                           double thickness) {
  std::vector<collision::Shape2D> shapes = obstacles;
  const Eigen::Vector2d mid = 0.5 * (lower + upper), size = upper - lower;
  const double t = thickness;
  shapes.emplace_back(collision::OrientedBox({lower.x() - 0.5 * t, mid.y()}, {t, size.y() + 2.0 * t}));
  shapes.emplace_back(collision::OrientedBox({upper.x() + 0.5 * t, mid.y()}, {t, size.y() + 2.0 * t}));
  shapes.emplace_back(collision::OrientedBox({mid.x(), lower.y() - 0.5 * t}, {size.x() + 2.0 * t, t}));
  shapes.emplace_back(collision::OrientedBox({mid.x(), upper.y() + 0.5 * t}, {size.x() + 2.0 * t, t}));
  return shapes;
}

/// The pose p given in the frame whose pose in the world is `frame`, in the world frame (the
/// inverse of curves::detail::relative_pose with scale 1).
inline Eigen::Vector3d from_frame(const Eigen::Vector3d& frame, const Eigen::Vector3d& p) {
  const double c = std::cos(frame.z()), s = std::sin(frame.z());
  return {frame.x() + c * p.x() - s * p.y(), frame.y() + s * p.x() + c * p.y(),
          std::remainder(p.z() + frame.z(), 2.0 * std::numbers::pi)};
}

}  // namespace detail

/// Plans the simple car from `start` to `goal` on a motion-primitive lattice over the checker's
/// world rasterised within the (x, y) rectangle of `bounds` (see the file comment). Throws
/// kinoplan::invalid_argument for bad options, a start that is not valid, a tricycle, or a robot
/// that is not one rigid body.
template <class Checker>
  requires detail::PlanarWorldChecker<Checker>
PlanResult<systems::SimpleCar> lattice_primitives(const systems::SimpleCar& car, const Checker& checker,
                                                  const Eigen::Vector3d& start, const Goal& goal,
                                                  const collision::StateBounds& bounds, const PlannerOptions& options) {
  static constexpr const char* where = "lattice-primitives";
  using S = systems::SimpleCar;
  const Eigen::Vector3d x0 = detail::checked_start(car, checker, start, goal, options, where);
  const CarSteering steering(car, where);  // refuses the tricycle
  if (checker.robot().linkage() != collision::Linkage::rigid || checker.robot().body_count() != 1)
    check::fail(where, "the robot must be one rigid body (the lattice sweeps one footprint)");
  const collision::Footprint& footprint = checker.robot().body(0);
  check::dimension(bounds.lower.size(), 3, where, "sample_bounds.lower");
  check::dimension(bounds.upper.size(), 3, where, "sample_bounds.upper");
  const Eigen::Vector2d lower = bounds.lower.head<2>(), upper = bounds.upper.head<2>();
  if (!lower.allFinite() || !upper.allFinite() || !(upper.x() > lower.x() && upper.y() > lower.y()))
    check::fail(where, "sample_bounds must be finite with lower < upper in x and y");

  detail::RunClock<S> clock(options);
  PlanResult<S> result;
  PlannerStats stats;
  const double rho = steering.radius();
  const double area = (upper - lower).prod();
  const double coarsest = std::sqrt(area / 4.0e6);  // at most about 4 million cells at first
  const double max_cells = 16.0e6;                    // and 16 million after refinements
  double r = options.lattice_resolution;
  if (r <= 0.0) {
    if (goal.tolerance()) r = std::min((*goal.tolerance())(0), (*goal.tolerance())(1));
    else r = 0.5 * *goal.radius();
    r = std::max(std::min(r, 0.125 * rho), coarsest);
  }
  int headings = options.lattice_headings;

  // The rasterisation: the bounds' rectangle and the walls in the start's frame.
  const double thickness = (upper - lower).norm() + 2.0 * footprint.bounding_radius() + 1.0;
  const std::vector<collision::Shape2D> shapes =
      detail::obstacles_and_walls(checker.world().obstacles(), lower, upper, thickness);
  Eigen::Vector2d box_lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector2d box_hi = -box_lo;
  for (const Eigen::Vector2d& corner : {lower, upper, Eigen::Vector2d(lower.x(), upper.y()), Eigen::Vector2d(upper.x(), lower.y())}) {
    const Eigen::Vector3d p = curves::detail::relative_pose(x0, {corner.x(), corner.y(), 0.0}, 1.0);
    box_lo = box_lo.cwiseMin(p.head<2>());
    box_hi = box_hi.cwiseMax(p.head<2>());
  }
  const Eigen::Vector3d goal_center(goal.center()(0), goal.center()(1), goal.center()(2));
  const Eigen::Vector3d goal_local = curves::detail::relative_pose(x0, goal_center, 1.0);

  std::string why = "lattice exhausted: no path";
  int refinements = 0;
  for (;; ++refinements) {
    // The grid: x_I at the centre of a cell, the box rounded outward.
    const Eigen::Vector2d origin = -r * ((-box_lo / r).array() - 0.5).ceil().matrix() - Eigen::Vector2d::Constant(0.5 * r);
    PrimitiveOptions po;
    po.headings = headings;
    po.resolution = r;
    po.turning_radius = rho;
    po.reverse = steering.family() == curves::Family::reeds_shepp;
    po.reverse_cost = options.lattice_reverse_cost;
    po.short_length = std::max(3.0 * r, rho * 2.0 * std::numbers::pi / headings);
    PrimitiveSet set = PrimitiveSet::generate(po);
    const Eigen::Vector2d cell_center_goal =
        origin + r * (((goal_local.head<2>() - origin) / r).array().floor() + 0.5).matrix();
    const double goal_heading = PrimitiveSet::heading_angle(set.nearest_heading(goal_local.z()), headings);
    const Eigen::Vector3d goal_lattice_world =
        detail::from_frame(x0, {cell_center_goal.x(), cell_center_goal.y(), goal_heading});
    if (!goal.contains(goal_lattice_world)) {
      if (refinements >= options.max_refinements) {
        why = "the goal's lattice state is outside X_G at every resolution tried (last: r = " +
              check::format_number(r) + " m, " + std::to_string(headings) + " headings)";
        break;
      }
      // Position or heading too coarse: refine whichever is off.
      Eigen::Vector3d heading_only = goal_center;
      heading_only.z() = goal_lattice_world.z();
      if (!goal.contains(heading_only) && headings * 2 <= 4096) headings *= 2;
      else r *= 0.5;
      continue;
    }
    // The box from `origin` (at or below box_lo), so that x_I is a cell centre.
    // h_curve's table over +-3 rho (within [48, 64] cells: 4.8 MB per goal heading at 72 headings).
    const int table_cells = std::clamp(static_cast<int>(std::ceil(3.0 * rho / r)), 48, 64);
    PrimitiveLattice lattice(collision::OccupancyGrid::from_shapes(shapes, origin, box_hi, r, x0), std::move(set),
                             footprint, table_cells);
    LatticeQueryOptions q;
    q.weight = options.lattice_weight;
    q.anytime = options.lattice_anytime;
    q.analytic_expansion = !options.lattice_anytime;
    if (goal.tolerance()) q.goal_heading_tolerance = (*goal.tolerance())(2);
    q.time_limit = std::min(options.time_limit, 1.0e9) - clock.elapsed();
    if (!(q.time_limit > 0.0)) {
      why = "time limit";
      break;
    }
    const LatticePath path = lattice.plan(Eigen::Vector3d::Zero(), goal_local, q);
    stats.iterations += path.expansions;
    stats.nodes += path.expansions;
    if (path.solved) {
      ActionTrajectoryOf<S> controls;
      for (const curves::CurvePath& curve : path.curves) steering.maneuver(curve).append_to(controls);
      if (detail::accept_controls(car, checker, goal, x0, std::move(controls), options.step, result, clock.start(),
                                  options, stats)) {
        why = path.message + " (r = " + check::format_number(r) + " m, " + std::to_string(headings) + " headings)";
      } else {
        why = "verification failed: the re-simulated lattice plan is not valid or misses X_G";
      }
      break;
    }
    why = path.message;
    if (path.message != "lattice exhausted: no path" || refinements >= options.max_refinements) break;
    if ((box_hi - box_lo).prod() / (0.25 * r * r) > max_cells) {
      why += " (not refined: r = " + check::format_number(0.5 * r) + " m would make more than 16 million cells)";
      break;
    }
    r *= 0.5;
  }
  result.message = why;
  clock.finish(result, stats, result.solved ? 0.0 : goal.distance(x0));
  return result;
}

}  // namespace kinoplan::planners
