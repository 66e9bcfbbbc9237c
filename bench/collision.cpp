// `kinoplan-bench collision`: state checks per second for a car footprint in a seeded world of 100
// obstacles (circles, oriented boxes, non-convex polygons in a 50 x 50 square), measured in the
// same run for
//   - ours: PlanarValidityChecker<SimpleCar>::is_valid, and World2D::collides directly;
//   - plain FCL: the same solids, one fcl::CollisionObjectd per convex piece, no broad phase,
//     fcl::collide against each until the first hit;
//   - OMPL's path: SE2StateSpace + SpaceInformation + a StateValidityChecker that turns the SE2
//     state into an FCL transform and asks a DynamicAABBTree manager over the same solids (as
//     OMPL.app's FCLStateValidityChecker does), called through si->isValid.
// Every state gets the same answer from all three, or the run fails (touching within 1e-9 aside).
// A further row times short segments: our segment_valid (clearance-certified bisection) against
// si->checkMotion (DiscreteMotionValidator, OMPL's default resolution: samples only).

#include <ompl/base/SpaceInformation.h>
#include <ompl/base/StateValidityChecker.h>
#include <ompl/base/spaces/SE2StateSpace.h>

#include <fcl/broadphase/broadphase_dynamic_AABB_tree.h>
#include <fcl/broadphase/default_broadphase_callbacks.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/convex.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/collision_object.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <random>
#include <sstream>
#include <variant>
#include <vector>

#include "collision/fcl_solids.hpp"
#include <kinoplan/collision/validity.hpp>
#include <kinoplan/collision/world.hpp>
#include <kinoplan/systems/wheeled.hpp>

#include "report.hpp"

namespace kinoplan::bench {
namespace {

namespace ob = ompl::base;
using collision::Circle;
using collision::Footprint;
using collision::OrientedBox;
using collision::Polygon;
using collision::Shape2D;
using V2 = Eigen::Vector2d;
using Pose = Eigen::Vector3d;

constexpr double kExtent = 50.0;        // the world is [0, 50]^2
constexpr double kTouching = 1e-9;      // disagreements allowed only this close to contact
constexpr double kTolerance = 0.01;     // our segment tolerance (a length in the workspace)

/// 100 seeded obstacles: circles, oriented boxes, and non-convex stars and L-shapes, in turn.
std::vector<Shape2D> random_world(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Shape2D> out;
  for (int i = 0; i < 100; ++i) {
    const V2 c(kExtent * u(rng), kExtent * u(rng));
    const double turn = 2 * kinoplan::pi * u(rng);
    switch (i % 4) {
      case 0: out.emplace_back(Circle(c, 0.5 + 1.0 * u(rng))); break;
      case 1: out.emplace_back(OrientedBox(c, V2(0.8 + 2.2 * u(rng), 0.8 + 2.2 * u(rng)), turn)); break;
      case 2: {  // a five-pointed star
        const double r = 1.0 + 1.0 * u(rng);
        std::vector<V2> p;
        for (int k = 0; k < 10; ++k) {
          const double a = turn + 2 * kinoplan::pi * k / 10;
          p.push_back(c + (k % 2 ? 0.45 : 1.0) * r * V2(std::cos(a), std::sin(a)));
        }
        out.emplace_back(Polygon(p));
        break;
      }
      default: {  // an L of arm length a and width w
        const double a = 1.5 + 1.5 * u(rng), w = 0.5 + 0.5 * u(rng);
        const double cs = std::cos(turn), sn = std::sin(turn);
        std::vector<V2> p;
        for (const V2& q : {V2(0, 0), V2(a, 0), V2(a, w), V2(w, w), V2(w, a), V2(0, a)})
          p.push_back(c + V2(cs * q.x() - sn * q.y(), sn * q.x() + cs * q.y()));
        out.emplace_back(Polygon(p));
      }
    }
  }
  return out;
}

// ---- the same solids in FCL, from src/collision/fcl_solids.hpp (world.hpp explains the mapping) --
using kinoplan::collision::fcl_solids::planar_transform;

fcl::Transform3d planar(const V2& p, double angle) { return planar_transform(p, angle); }

std::vector<std::unique_ptr<fcl::CollisionObjectd>> fcl_objects(const Shape2D& shape) {
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> out;
  for (const auto& solid : kinoplan::collision::fcl_solids::solids(shape))
    out.push_back(std::make_unique<fcl::CollisionObjectd>(solid.geometry, solid.local));
  return out;
}

/// The car: a 1.5 x 0.8 box whose centre is 0.5 ahead of the rear axle (the pose's origin).
const V2 kCarCenter(0.5, 0.0), kCarSize(1.5, 0.8);

/// Baseline (a): every obstacle piece, fcl::collide one after another until the first contact.
class PlainFcl {
public:
  explicit PlainFcl(const std::vector<Shape2D>& world)
      : robot_(std::make_shared<fcl::Boxd>(kCarSize.x(), kCarSize.y(), 2.0)), local_(planar(kCarCenter, 0.0)) {
    for (const auto& shape : world)
      for (auto& o : fcl_objects(shape)) objects_.push_back(std::move(o));
  }
  bool collides(const Pose& q) {
    robot_.setTransform(planar(q.head<2>(), q.z()) * local_);
    for (const auto& o : objects_) {
      result_.clear();
      if (fcl::collide(&robot_, o.get(), request_, result_) > 0) return true;
    }
    return false;
  }
  std::size_t size() const { return objects_.size(); }

private:
  fcl::CollisionObjectd robot_;
  fcl::Transform3d local_;
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> objects_;
  fcl::CollisionRequestd request_;
  fcl::CollisionResultd result_;
};

/// Baseline (b): an OMPL user's StateValidityChecker in the manner of OMPL.app's
/// FCLStateValidityChecker, with FCL's broad phase over the obstacle pieces.
class FclValidityChecker : public ob::StateValidityChecker {
public:
  FclValidityChecker(ob::SpaceInformation* si, const std::vector<Shape2D>& world)
      : ob::StateValidityChecker(si),
        robot_(std::make_shared<fcl::Boxd>(kCarSize.x(), kCarSize.y(), 2.0)),
        local_(planar(kCarCenter, 0.0)) {
    for (const auto& shape : world)
      for (auto& o : fcl_objects(shape)) objects_.push_back(std::move(o));
    for (const auto& o : objects_) manager_.registerObject(o.get());
    manager_.setup();
  }
  bool isValid(const ob::State* state) const override {
    const auto* s = state->as<ob::SE2StateSpace::StateType>();
    robot_.setTransform(planar(V2(s->getX(), s->getY()), s->getYaw()) * local_);
    robot_.computeAABB();
    fcl::DefaultCollisionData<double> data;
    manager_.collide(&robot_, &data, fcl::DefaultCollisionFunction<double>);
    return !data.result.isCollision();
  }

private:
  mutable fcl::CollisionObjectd robot_;  // one checker per thread, as in OMPL.app
  fcl::Transform3d local_;
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> objects_;
  mutable fcl::DynamicAABBTreeCollisionManagerd manager_;
};

/// Times `check(i)` over `count` items, `repeats` times: items per second (median); `answers`
/// holds the answers of the last repeat.
template <class Check>
double rate(std::size_t count, int repeats, std::vector<char>& answers, Check check) {
  answers.assign(count, 0);
  std::vector<double> seconds;
  for (int r = 0; r < repeats; ++r)
    seconds.push_back(time_once([&] {
      for (std::size_t i = 0; i < count; ++i) answers[i] = check(i) ? 1 : 0;
    }));
  return static_cast<double>(count) / median(seconds);
}

Comparison row(const std::string& problem, const std::string& metric, const std::string& baseline, double ours,
               double theirs, int repeats, double disagreements) {
  return Comparison{"collision", problem, metric, baseline, ours, theirs, repeats, disagreements};
}

std::string pose_text(const Pose& q) {
  std::ostringstream s;
  s.precision(17);
  s << "(" << q.x() << ", " << q.y() << ", " << q.z() << ")";
  return s.str();
}

}  // namespace

std::vector<Comparison> run_collision_suite(const Options& options) {
  const int repeats = options.repeats;
  const auto count = static_cast<std::size_t>(std::max(1L, std::lround(200000 * options.scale)));
  const auto segment_count = static_cast<std::size_t>(std::max(1L, std::lround(20000 * options.scale)));
  auto progress = [&](const std::string& what) {
    if (options.progress) std::cerr << "[collision] " << what << " (" << repeats << " repeats)\n";
  };

  const std::vector<Shape2D> shapes = random_world(20261214);
  collision::World2D world;
  for (const auto& s : shapes) world.add(s);
  const Footprint car(OrientedBox(kCarCenter, kCarSize, 0.0));
  // Shrunk by 1e-9 on every side: a pose where the car collides but the shrunk car does not is a
  // contact within 1e-9 (penetration below 1e-9), where either answer is acceptable.
  const Footprint shrunk(OrientedBox(kCarCenter, kCarSize - V2::Constant(2 * kTouching), 0.0));
  const systems::SimpleCar sys;
  const collision::PlanarValidityChecker<systems::SimpleCar> checker(world, car, sys, kTolerance);
  PlainFcl plain(shapes);

  auto space = std::make_shared<ob::SE2StateSpace>();
  ob::RealVectorBounds bounds(2);
  bounds.setLow(0.0);
  bounds.setHigh(kExtent);
  space->setBounds(bounds);
  auto si = std::make_shared<ob::SpaceInformation>(space);
  si->setStateValidityChecker(std::make_shared<FclValidityChecker>(si.get(), shapes));
  si->setup();  // DiscreteMotionValidator at the default resolution

  std::mt19937_64 rng(20261215);
  std::uniform_real_distribution<double> position(0.0, kExtent), heading(-kinoplan::pi, kinoplan::pi);
  std::vector<Pose> poses(count);
  for (auto& q : poses) q = Pose(position(rng), position(rng), heading(rng));
  std::vector<ob::State*> states;
  auto make_state = [&](const Pose& q) {
    ob::State* s = si->allocState();
    auto* se2 = s->as<ob::SE2StateSpace::StateType>();
    se2->setXY(q.x(), q.y());
    se2->setYaw(q.z());
    return s;
  };
  for (const auto& q : poses) states.push_back(make_state(q));

  const std::string world_text = "car, 100 obstacles:";
  progress(world_text + " " + std::to_string(count) + " poses, " + std::to_string(world.piece_count()) +
           " convex pieces");
  std::vector<char> checker_ok, collides_ok, plain_ok, ompl_ok;
  const double r_checker = rate(count, repeats, checker_ok, [&](std::size_t i) { return checker.is_valid(poses[i]); });
  const double r_world = rate(count, repeats, collides_ok, [&](std::size_t i) { return !world.collides(car, poses[i]); });
  const double r_plain = rate(count, repeats, plain_ok, [&](std::size_t i) { return !plain.collides(poses[i]); });
  const double r_ompl = rate(count, repeats, ompl_ok, [&](std::size_t i) { return si->isValid(states[i]); });

  // State-by-state agreement; a disagreement must be a touching case.
  int disagreements = 0, errors = 0;
  std::size_t valid = 0;
  for (std::size_t i = 0; i < count; ++i) {
    valid += checker_ok[i];
    if (checker_ok[i] == collides_ok[i] && checker_ok[i] == plain_ok[i] && checker_ok[i] == ompl_ok[i]) continue;
    ++disagreements;
    const bool touching = world.clearance(car, poses[i]) <= kTouching && !world.collides(shrunk, poses[i]);
    if (!touching) ++errors;
    std::cerr << "[collision] disagreement at pose " << pose_text(poses[i]) << ": checker " << int(checker_ok[i])
              << ", World2D " << int(collides_ok[i]) << ", plain FCL " << int(plain_ok[i]) << ", OMPL "
              << int(ompl_ok[i]) << (touching ? " (touching within 1e-9: accepted)" : " (ERROR)") << "\n";
  }
  progress(std::to_string(valid) + " of " + std::to_string(count) + " poses valid, " + std::to_string(disagreements) +
           " disagreements");
  if (errors > 0) {
    std::cerr << "kinoplan-bench collision: " << errors << " disagreements that are not touching cases\n";
    std::exit(1);
  }

  const std::string plain_name = "FCL fcl::collide per piece (" + std::to_string(plain.size()) + "), no broad phase";
  const std::string ompl_name = "OMPL si->isValid, SE2 + FCL DynamicAABBTree";
  std::vector<Comparison> rows;
  rows.push_back(row(world_text + " is_valid", "checks/s", plain_name, r_checker, r_plain, repeats, disagreements));
  rows.push_back(row(world_text + " is_valid", "checks/s", ompl_name, r_checker, r_ompl, repeats, disagreements));
  rows.push_back(row(world_text + " collides", "checks/s", plain_name, r_world, r_plain, repeats, disagreements));
  rows.push_back(row(world_text + " collides", "checks/s", ompl_name, r_world, r_ompl, repeats, disagreements));

  // Short segments from valid starts: up to 1.5 of travel and 0.5 rad of turn.
  std::vector<std::pair<Pose, Pose>> segments;
  std::uniform_real_distribution<double> u(0.0, 1.0);
  while (segments.size() < segment_count) {
    const Pose a(position(rng), position(rng), heading(rng));
    if (world.collides(car, a)) continue;
    const double d = 1.5 * u(rng), dir = 2 * kinoplan::pi * u(rng);
    // The end heading wrapped into [-pi, pi): OMPL's SO2 insists (same pose for us).
    segments.emplace_back(a, Pose(a.x() + d * std::cos(dir), a.y() + d * std::sin(dir),
                                  wrap_angle(a.z() + 0.5 * (2 * u(rng) - 1))));
  }
  std::vector<ob::State*> starts, ends;
  for (const auto& [a, b] : segments) {
    starts.push_back(make_state(a));
    ends.push_back(make_state(b));
  }
  progress("short segments: " + std::to_string(segment_count) + ", our tolerance " + std::to_string(kTolerance) +
           ", OMPL longest valid segment " + std::to_string(si->getStateValidityCheckingResolution() * si->getMaximumExtent()));
  std::vector<char> our_seg, ompl_seg;
  const double r_seg = rate(segment_count, repeats, our_seg,
                            [&](std::size_t i) { return checker.segment_valid(segments[i].first, segments[i].second); });
  const double r_motion = rate(segment_count, repeats, ompl_seg, [&](std::size_t i) { return si->checkMotion(starts[i], ends[i]); });
  // Ours is certified by clearance: OMPL finding a collision we did not is an error; OMPL missing
  // one between its samples is the weaker guarantee, counted.
  int ompl_missed = 0, segment_disagreements = 0;
  for (std::size_t i = 0; i < segment_count; ++i) {
    if (our_seg[i] == ompl_seg[i]) continue;
    ++segment_disagreements;
    if (!our_seg[i]) {
      ++ompl_missed;
    } else {
      std::cerr << "[collision] segment " << pose_text(segments[i].first) << " -> " << pose_text(segments[i].second)
                << ": ours valid, OMPL invalid\n";
      ++errors;  // counted only
    }
  }
  // (Our guarantee admits grazes of depth at most tolerance / 2, so one of OMPL's samples may in
  // principle land in one: reported, not fatal.)
  progress(std::to_string(segment_disagreements) + " segment disagreements: " + std::to_string(ompl_missed) +
           " collisions OMPL's samples missed, " + std::to_string(errors) + " found by OMPL only");
  rows.push_back(row(world_text + " segments", "segments/s",
                     "OMPL si->checkMotion (DiscreteMotionValidator: samples; ours certified, guarantees differ)", r_seg,
                     r_motion, repeats, segment_disagreements));

  for (ob::State* s : states) si->freeState(s);
  for (ob::State* s : starts) si->freeState(s);
  for (ob::State* s : ends) si->freeState(s);
  return rows;
}

}  // namespace kinoplan::bench
