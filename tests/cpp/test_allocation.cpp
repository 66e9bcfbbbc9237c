// The hot loop of the simulator (propagate a fixed-size system) never touches the heap.
#include <catch2/catch.hpp>

#include "allocation_counter.hpp"

#include <kinoplan/kinoplan.hpp>

using namespace kinoplan;

TEST_CASE("advance allocates nothing for fixed-size systems", "[allocation]") {
  systems::Unicycle unicycle;
  systems::Pendulum pendulum;
  systems::IntegratorChain<2, 3> chain;
  Euler euler;
  RK4 rk4;
  RK45 rk45;
  ExactLinear exact;
  Eigen::Vector3d x(0, 0, 0);
  Eigen::Vector2d p(1.0, 0.0);
  Eigen::Matrix<double, 6, 1> c = Eigen::Matrix<double, 6, 1>::Zero();
  c = advance(exact, chain, c, Eigen::Vector3d(0.1, 0.2, 0.3), 1.0, 0.1);  // fills the cache
  const long before = allocations.load();
  for (int i = 0; i < 100; ++i) {
    x = advance(euler, unicycle, x, Eigen::Vector2d(1.0, 0.5), 0.5, 0.01);
    x = advance(rk4, unicycle, x, Eigen::Vector2d(1.0, 0.5), 0.5, 0.01);
    x = advance(rk45, unicycle, x, Eigen::Vector2d(1.0, -0.5), 0.5, 0.01);
    p = advance(rk4, pendulum, p, Eigen::Matrix<double, 1, 1>(0.0), 0.5, 0.01);
    c = advance(exact, chain, c, Eigen::Vector3d(0.1, 0.2, 0.3), 1.0, 0.1);
  }
  CHECK(allocations.load() - before == 0);
  CHECK(std::isfinite(x.sum() + p.sum() + c.sum()));
}

namespace {
/// Heap allocations made by `work` (run once beforehand so that lazy caches are filled).
template <class Work>
long allocations_of(Work&& work) {
  work();
  const long before = allocations.load();
  work();
  return allocations.load() - before;
}
}  // namespace

TEST_CASE("the catalog's run-time-sized models propagate without allocating", "[allocation]") {
  // Their states have bounded storage (Eigen's MaxRows), so RK4 and RK45 stay on the stack.
  RK4 rk4;
  RK45 rk45;
  const systems::TrailerCar trailers({1.0, 0.6, 1.0, {1.0, 0.8, 1.2, 0.9}});
  systems::TrailerCar::State xt = systems::TrailerCar::State::Zero(7);
  CHECK(allocations_of([&] {
          xt = advance(rk4, trailers, xt, Eigen::Vector2d(1.0, 0.3), 1.0, 0.01);
          xt = advance(rk45, trailers, xt, Eigen::Vector2d(-1.0, 0.1), 1.0, 0.01);
        }) == 0);
  const systems::RigidBody3D body(2.0, Eigen::Vector3d(1, 2, 3).asDiagonal(),
                                  {systems::Thruster{{0, 0, 0}, {1, 0, 0}, 1.0},
                                   systems::Thruster{{1, 0, 0}, {0, 1, 0}, 1.0}});
  systems::RigidBody3D::State xb = systems::RigidBody3D::State::Zero();
  xb(6) = 1.0;
  systems::RigidBody3D::Action thrust(2);
  thrust << 0.5, 0.2;
  CHECK(allocations_of([&] {
          xb = advance(rk4, body, xb, thrust, 1.0, 0.01);
          xb = advance(rk45, body, xb, thrust, 1.0, 0.01);
        }) == 0);
  const systems::PlanarArm arm({{1.0, 0.8, 0.6}, {0.5, 0.4, 0.3}, {1.0, 0.8, 0.6}, {0.1, 0.08, 0.06}});
  systems::PlanarArm::State xa = systems::PlanarArm::State::Zero(6);
  systems::PlanarArm::Action torque(3);
  torque << 0.3, 0.2, 0.1;
  CHECK(allocations_of([&] { xa = advance(rk4, arm, xa, torque, 0.5, 0.01); }) == 0);
  const systems::SimpleCar car({1.5, 0.6, systems::CarSpeeds::reeds_shepp});
  Eigen::Vector3d xc = Eigen::Vector3d::Zero();
  CHECK(allocations_of([&] { xc = advance(rk4, car, xc, Eigen::Vector2d(-1.0, 0.6), 1.0, 0.01); }) == 0);
  CHECK(std::isfinite(xt.sum() + xb.sum() + xa.sum() + xc.sum()));
}

TEST_CASE("planar collision queries and segment checks allocate nothing", "[allocation]") {
  collision::World2D world;
  world.add_circle(Eigen::Vector2d(3.0, 0.5), 0.7);
  world.add_box(Eigen::Vector2d(-2.0, 1.0), Eigen::Vector2d(1.0, 3.0), 0.4);
  world.add_polygon({{5, 5}, {7, 5}, {7, 7}, {6, 6}, {5, 7}});  // non-convex: two pieces
  const collision::PlanarValidityChecker<systems::SimpleCar> checker(
      world, collision::Footprint::box(Eigen::Vector2d(1.5, 0.8)), systems::SimpleCar(), 0.01);
  const Eigen::Vector3d a(0.0, 0.0, 0.0), b(1.0, 4.0, 1.0), c(6.0, 3.0, -2.0);
  double sink = 0.0;
  const long count = allocations_of([&] {
    for (int i = 0; i < 20; ++i) {
      sink += world.clearance(checker.footprint(), a) + world.clearance(checker.footprint(), c);
      sink += checker.is_valid(b) + checker.segment_valid(a, b) + checker.segment_valid(b, c);
    }
  });
  CHECK(count == 0);
  CHECK(std::isfinite(sink));
}
