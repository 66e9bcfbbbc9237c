// The hot loop of the simulator (propagate a fixed-size system) never touches the heap.
#include <catch2/catch.hpp>

#include <atomic>
#include <cstdlib>
#include <new>

#include <kinoplan/kinoplan.hpp>

namespace {
std::atomic<long> allocations{0};
}

void* operator new(std::size_t size) {
  ++allocations;
  if (void* p = std::malloc(size ? size : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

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
