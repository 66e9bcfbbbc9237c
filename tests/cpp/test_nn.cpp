// Nearest-neighbour search (include/kinoplan/nn/kdtree.hpp) against an independent brute-force
// scan with Topology::distance: nearest, k-nearest and radius queries must agree exactly (same ids,
// same distances, ties by the smaller id), including points and queries crowded at the angle wrap
// +-pi and at the quaternion antipodes q ~ -q, with insertions interleaved with queries and
// deactivated points.
#include <catch2/catch.hpp>

#if defined(KINOPLAN_NN_COUNT_ALLOCATIONS) && defined(__GNUC__) && !defined(__clang__)
// See test_allocation.cpp: false positives of GCC about the replaced operator new.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#pragma GCC diagnostic ignored "-Wrestrict"
#endif

#include <Eigen/Geometry>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>
#include <random>
#include <vector>

#include <kinoplan/core/errors.hpp>
#include <kinoplan/core/topology.hpp>
#include <kinoplan/nn/kdtree.hpp>

#include "ompl_control.hpp"  // bench/: the benchmark's OMPL adapter

#ifdef KINOPLAN_NN_COUNT_ALLOCATIONS
#include "allocation_counter.hpp"
#endif

using kinoplan::pi;
using kinoplan::Topology;
using kinoplan::nn::closer;
using kinoplan::nn::KdTree;
using kinoplan::nn::Neighbor;

namespace {

using Points = std::vector<Eigen::VectorXd>;

// ----- the spaces -----------------------------------------------------------------------------

Topology plane() { return Topology(2); }

// SE(2) = R^2 x S^1 with a heading weight.
Topology se2() {
  Topology t(3);
  t.set_angle(2).set_weight(0, 1.0).set_weight(1, 0.7).set_weight(2, 2.5);
  return t;
}

// Car with three trailers: (x, y, theta_0, theta_1, theta_2, theta_3), R^2 x (S^1)^4.
Topology trailers() {
  Topology t(6);
  for (int i = 2; i < 6; ++i) t.set_angle(i).set_weight(i, 0.5 + 0.3 * i);
  return t;
}

// Rigid body: position (3), unit quaternion (4), velocity (3), angular velocity (3).
Topology rigid_body() {
  Topology t(13);
  t.set_quaternion(3);
  t.set_weight(3, 1.7);  // the rotation angle's weight
  for (int i = 7; i < 13; ++i) t.set_weight(i, 0.2);
  return t;
}

// ----- random states, crowded where the metric is tricky ---------------------------------------

// A state of `t`: reals uniform in [-1, 1]; angles either uniform or within 0.05 of +-pi
// (sometimes given unwrapped, off by a full turn); quaternions either uniform or small rotations
// of a few base orientations, with a random sign (q and -q are the same orientation).
Eigen::VectorXd random_state(const Topology& t, std::mt19937_64& rng, const std::vector<Eigen::Vector4d>& bases) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0), u01(0.0, 1.0);
  Eigen::VectorXd x(t.dim());
  for (int i = 0; i < t.dim(); ++i) {
    switch (t.kind(i)) {
      case kinoplan::CoordinateKind::real:
        x(i) = unit(rng);
        break;
      case kinoplan::CoordinateKind::angle: {
        const double r = u01(rng);
        if (r < 0.4) {
          x(i) = pi * unit(rng);
        } else {
          x(i) = (unit(rng) < 0 ? -pi : pi) + 0.05 * unit(rng);  // at the wrap, on either side
          if (r > 0.9) x(i) += (unit(rng) < 0 ? -2.0 : 2.0) * pi;  // an unwrapped representative
          else x(i) = kinoplan::wrap_angle(x(i));
        }
        break;
      }
      case kinoplan::CoordinateKind::quaternion: {
        Eigen::Vector4d q;
        if (u01(rng) < 0.3) {
          q = Eigen::Vector4d(unit(rng), unit(rng), unit(rng), unit(rng)).normalized();
        } else {
          const Eigen::Vector4d& b = bases[static_cast<std::size_t>(rng() % bases.size())];
          q = (b + 0.05 * Eigen::Vector4d(unit(rng), unit(rng), unit(rng), unit(rng))).normalized();
        }
        if (u01(rng) < 0.5) q = -q;
        for (int k = 0; k < 4; ++k) x(i + k) = q(k);
        i += 3;
        break;
      }
    }
  }
  return x;
}

std::vector<Eigen::Vector4d> quaternion_bases(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::vector<Eigen::Vector4d> bases{Eigen::Vector4d(1, 0, 0, 0), Eigen::Vector4d(0, 1, 0, 0)};
  for (int j = 0; j < 3; ++j) bases.push_back(Eigen::Vector4d(unit(rng), unit(rng), unit(rng), unit(rng)).normalized());
  return bases;
}

// ----- the independent answer: scan everything --------------------------------------------------

std::vector<Neighbor> brute_sorted(const Topology& t, const Points& points, const std::vector<char>& active,
                                   const Eigen::VectorXd& x) {
  std::vector<Neighbor> all;
  for (std::size_t i = 0; i < points.size(); ++i)
    if (active[i]) all.push_back({static_cast<int>(i), t.distance(points[i], x)});
  std::sort(all.begin(), all.end(), [](const Neighbor& a, const Neighbor& b) {
    return a.distance != b.distance ? a.distance < b.distance : a.id < b.id;
  });
  return all;
}

bool same(const std::vector<Neighbor>& a, const std::vector<Neighbor>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (a[i].id != b[i].id || a[i].distance != b[i].distance) return false;
  return true;
}

template <int Dim>
struct Checker {
  const KdTree<Dim>& tree;
  const Points& points;
  const std::vector<char>& active;
  std::vector<Neighbor> got;
  long failures = 0, checks = 0;

  void query(const Eigen::VectorXd& x, std::mt19937_64& rng) {
    const std::vector<Neighbor> all = brute_sorted(tree.topology(), points, active, x);
    ++checks;
    // nearest
    const Neighbor n = tree.nearest(x);
    const Neighbor expected = all.empty() ? Neighbor{} : all.front();
    if (n.id != expected.id || n.distance != expected.distance) ++failures;
    // k nearest, k around and beyond the size
    for (const int k : {1, 4, 17}) {
      tree.k_nearest(x, k, got);
      const std::vector<Neighbor> want(all.begin(), all.begin() + std::min<std::ptrdiff_t>(k, std::ssize(all)));
      if (!same(got, want)) ++failures;
    }
    // radius: exactly at the distance of the 9th neighbour (the boundary is inclusive) and a random one
    if (!all.empty()) {
      const double radii[2] = {all[std::min<std::size_t>(8, all.size() - 1)].distance,
                               std::uniform_real_distribution<double>(0.0, 0.6)(rng)};
      for (const double r : radii) {
        tree.within_radius(x, r, got);
        std::vector<Neighbor> want;
        for (const Neighbor& a : all)
          if (a.distance <= r) want.push_back(a);
        if (!same(got, want)) ++failures;
      }
    }
  }
};

// Inserts `count` points one at a time, querying every `every` insertions, deactivating about a
// fifth of the points along the way; then queries `final_queries` more times.
template <int Dim>
void check_against_brute_force(const Topology& t, int count, int every, int final_queries, std::uint64_t seed,
                               int bucket_size = 12) {
  std::mt19937_64 rng(seed);
  const std::vector<Eigen::Vector4d> bases = quaternion_bases(rng);
  KdTree<Dim> tree(t, bucket_size);
  Points points;
  std::vector<char> active;
  Checker<Dim> checker{tree, points, active, {}};
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  checker.query(random_state(t, rng, bases), rng);  // empty structure
  for (int i = 0; i < count; ++i) {
    Eigen::VectorXd x = random_state(t, rng, bases);
    if (i > 0 && u01(rng) < 0.05) x = points[static_cast<std::size_t>(rng() % points.size())];  // exact ties
    REQUIRE(tree.add(x) == i);
    points.push_back(x);
    active.push_back(1);
    if (u01(rng) < 0.2) {
      const int victim = static_cast<int>(rng() % points.size());
      tree.deactivate(victim);
      active[static_cast<std::size_t>(victim)] = 0;
    } else if (u01(rng) < 0.06) {  // and some come back (activate: rdt-rc's change of model)
      const int back = static_cast<int>(rng() % points.size());
      tree.activate(back);
      active[static_cast<std::size_t>(back)] = 1;
    }
    if (i % every == 0) {
      checker.query(random_state(t, rng, bases), rng);
      checker.query(points[static_cast<std::size_t>(rng() % points.size())], rng);  // a stored point
    }
  }
  for (int q = 0; q < final_queries; ++q) checker.query(random_state(t, rng, bases), rng);
  INFO("failures " << checker.failures << " of " << checker.checks << " queries");
  CHECK(checker.failures == 0);
  CHECK(checker.checks > final_queries);
  int active_count = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    active_count += active[i];
    CHECK(tree.is_active(static_cast<int>(i)) == (active[i] != 0));
  }
  CHECK(tree.active_size() == active_count);
  // Points come back exactly as inserted.
  for (std::size_t i = 0; i < points.size(); i += 37) CHECK(Eigen::VectorXd(tree.point(static_cast<int>(i))) == points[i]);
}

}  // namespace

TEST_CASE("kd-tree matches brute force in the plane", "[nn]") {
  check_against_brute_force<2>(plane(), 3000, 5, 1000, 1);
  check_against_brute_force<Eigen::Dynamic>(plane(), 2000, 7, 500, 2, 2);
}

TEST_CASE("kd-tree matches brute force in SE(2) across the angle wrap", "[nn]") {
  check_against_brute_force<3>(se2(), 4000, 5, 2000, 3);
  check_against_brute_force<Eigen::Dynamic>(se2(), 2000, 7, 500, 4, 5);
}

TEST_CASE("kd-tree matches brute force for a car with three trailers", "[nn]") {
  check_against_brute_force<6>(trailers(), 4000, 5, 2000, 5);
}

TEST_CASE("kd-tree matches brute force for a rigid body with a quaternion", "[nn]") {
  check_against_brute_force<13>(rigid_body(), 4000, 5, 2000, 6);
  check_against_brute_force<Eigen::Dynamic>(rigid_body(), 1500, 7, 500, 7, 3);
}

namespace {

// ----- MetricCombination::block_sum -----------------------------------------------------------

Topology summed(Topology t) {
  t.set_combination(kinoplan::MetricCombination::block_sum);
  return t;
}

// OMPL's distance between a and b in the benchmark adapter's compound space for t (RealVector
// runs of equal weight, an SO2 per angle, an SO3 per quaternion), measured OMPL's way (`compound`:
// the weighted sum of the subspaces' distances) or ours (L2 of the weighted subspace distances).
double ompl_distance(const Topology& t, kinoplan::bench::ompl_control::OmplMetric metric, Eigen::VectorXd a,
                     Eigen::VectorXd b) {
  const kinoplan::collision::StateBounds bounds{Eigen::VectorXd::Constant(t.dim(), -10.0),
                                                Eigen::VectorXd::Constant(t.dim(), 10.0)};
  const kinoplan::bench::ompl_control::StateLayout layout(t, bounds, metric);
  const ompl::base::StateSpacePtr& space = layout.space();
  t.normalize(a);  // OMPL's SO2 distance wants angles in [-pi, pi]
  t.normalize(b);
  ompl::base::State* sa = space->allocState();
  ompl::base::State* sb = space->allocState();
  layout.to_ompl(a, sa);
  layout.to_ompl(b, sb);
  const double d = space->distance(sa, sb);
  space->freeState(sa);
  space->freeState(sb);
  return d;
}

}  // namespace

TEST_CASE("block_sum distance is OMPL's compound-space distance, L2 the adapter's 'ours'", "[nn][block_sum]") {
  std::mt19937_64 rng(31);
  const std::vector<Eigen::Vector4d> bases = quaternion_bases(rng);
  using kinoplan::bench::ompl_control::OmplMetric;
  for (const Topology& t : {summed(se2()), summed(trailers()), summed(rigid_body())}) {
    Topology l2 = t;
    l2.set_combination(kinoplan::MetricCombination::euclidean);
    for (int k = 0; k < 1000; ++k) {
      const Eigen::VectorXd a = random_state(t, rng, bases), b = random_state(t, rng, bases);
      const double ours = t.distance(a, b);
      CHECK(ours == Approx(ompl_distance(t, OmplMetric::compound, a, b)).epsilon(1e-9).margin(1e-7));
      CHECK(ours >= l2.distance(a, b) * (1 - 1e-12));
      // And the adapter's `--ompl-metric ours` space measures our default L2 distance.
      CHECK(l2.distance(a, b) == Approx(ompl_distance(t, OmplMetric::ours, a, b)).epsilon(1e-9).margin(1e-7));
    }
  }
  // Closed form: SE(2) with weights (1, 0.7, 2.5): blocks {x}, {y} (unequal weights) and {theta}.
  const Topology t = summed(se2());
  CHECK(t.block_count() == 3);
  CHECK(t.distance(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(3, 4, 0.1)) == Approx(3 + 0.7 * 4 + 2.5 * 0.1));
  Topology equal(3);
  equal.set_angle(2).set_combination(kinoplan::MetricCombination::block_sum);
  CHECK(equal.block_count() == 2);
  CHECK(equal.distance(Eigen::Vector3d(0, 0, pi - 0.1), Eigen::Vector3d(3, 4, -pi + 0.1)) == Approx(5.2));
}

TEST_CASE("kd-tree matches brute force under block_sum", "[nn][block_sum]") {
  check_against_brute_force<3>(summed(se2()), 3000, 5, 1000, 41);
  check_against_brute_force<6>(summed(trailers()), 3000, 5, 1000, 42);
  check_against_brute_force<13>(summed(rigid_body()), 3000, 5, 1000, 43);
  check_against_brute_force<Eigen::Dynamic>(summed(rigid_body()), 1500, 7, 500, 44, 3);
}

TEST_CASE("queries near the wrap find the neighbour on the other side", "[nn]") {
  // Closed form: headings pi - 0.01 and -pi + 0.01 are 0.02 apart; 0 is pi - 0.01 away.
  KdTree<3> tree(se2());
  for (int i = 0; i < 200; ++i) tree.add(Eigen::Vector3d(0, 0, -pi + 0.5 * i / 200.0 + 0.01));  // just above -pi
  tree.add(Eigen::Vector3d(0, 0, 0.0));
  const Neighbor n = tree.nearest(Eigen::Vector3d(0, 0, pi - 0.01));
  CHECK(n.id == 0);
  CHECK(n.distance == Approx(2.5 * 0.02).epsilon(1e-12));
}

TEST_CASE("q and -q are the same orientation for the tree", "[nn]") {
  KdTree<13> tree(rigid_body());
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  Eigen::Matrix<double, 13, 1> x = Eigen::Matrix<double, 13, 1>::Zero();
  const Eigen::Vector4d base = Eigen::Vector4d(0.3, -0.5, 0.2, 0.7).normalized();
  for (int i = 0; i < 500; ++i) {
    const Eigen::Vector4d q = (base + 0.3 * Eigen::Vector4d(unit(rng), unit(rng), unit(rng), unit(rng))).normalized();
    x.segment<4>(3) = q;
    tree.add(x);
  }
  x.segment<4>(3) = base;
  const int target = tree.add(x);
  x.segment<4>(3) = -base;  // the query is the antipode of the target: distance 0
  const Neighbor n = tree.nearest(x);
  CHECK(n.id == target);
  CHECK(n.distance == Approx(0.0).margin(1e-7));
}

TEST_CASE("sorted insertion keeps the tree shallow", "[nn]") {
  // An outward-growing tree inserts in sorted order; the balance rule keeps the depth logarithmic.
  KdTree<2> tree(plane());
  const int n = 20000;
  for (int i = 0; i < n; ++i) tree.add(Eigen::Vector2d(i * 1e-3, 0.5 * std::sin(i * 1e-3)));
  CHECK(tree.depth() <= std::log(n) / std::log(1.0 / KdTree<2>::alpha) + 10);
  const Neighbor m = tree.nearest(Eigen::Vector2d(12.3456, 0.5 * std::sin(12.3456)));
  CHECK(m.id == 12346);
}

TEST_CASE("identical points are answered by the smallest active id", "[nn]") {
  KdTree<Eigen::Dynamic> tree(se2(), 4);
  for (int i = 0; i < 100; ++i) tree.add(Eigen::Vector3d(0.25, -0.5, 1.0));  // one unsplittable leaf
  CHECK(tree.nearest(Eigen::Vector3d(0, 0, 0)).id == 0);
  tree.deactivate(0);
  tree.deactivate(1);
  CHECK(tree.nearest(Eigen::Vector3d(0, 0, 0)).id == 2);
  std::vector<Neighbor> out;
  tree.k_nearest(Eigen::Vector3d(0, 0, 0), 3, out);
  REQUIRE(out.size() == 3);
  CHECK(out[0].id == 2);
  CHECK(out[2].id == 4);
  for (int i = 2; i < 100; ++i) tree.deactivate(i);
  CHECK(tree.nearest(Eigen::Vector3d(0, 0, 0)).id == -1);
  tree.within_radius(Eigen::Vector3d(0, 0, 0), 10.0, out);
  CHECK(out.empty());
  CHECK(tree.active_size() == 0);
  tree.activate(7);
  tree.activate(7);  // idempotent
  CHECK(tree.active_size() == 1);
  CHECK(tree.nearest(Eigen::Vector3d(0, 0, 0)).id == 7);
}

TEST_CASE("kd-tree rejects bad input", "[nn]") {
  using kinoplan::invalid_argument;
  CHECK_THROWS_AS(KdTree<3>(plane()), invalid_argument);
  CHECK_THROWS_AS(KdTree<Eigen::Dynamic>(se2(), 1), invalid_argument);
  KdTree<Eigen::Dynamic> tree(se2());
  CHECK_THROWS_AS(tree.add(Eigen::Vector2d(0, 0)), invalid_argument);
  CHECK_THROWS_AS(tree.add(Eigen::Vector3d(0, NAN, 0)), invalid_argument);
  tree.add(Eigen::Vector3d(0, 0, 0));
  CHECK_THROWS_AS(tree.deactivate(1), invalid_argument);
  CHECK_THROWS_AS(tree.activate(1), invalid_argument);
  std::vector<Neighbor> out;
  CHECK_THROWS_AS(tree.within_radius(Eigen::Vector3d(0, 0, 0), -1.0, out), invalid_argument);
  CHECK_THROWS_AS(tree.k_nearest(Eigen::Vector3d(0, 0, 0), -1, out), invalid_argument);
  KdTree<13> body(rigid_body());
  CHECK_THROWS_AS(body.add(Eigen::Matrix<double, 13, 1>::Zero()), invalid_argument);  // zero quaternion
  CHECK_THROWS_WITH(tree.nearest(Eigen::Vector2d(0, 0)), Catch::Contains("KdTree::nearest: x must have 3 entries"));
}

#ifdef KINOPLAN_NN_COUNT_ALLOCATIONS
TEST_CASE("queries allocate nothing once the output vectors are warm", "[nn][allocation]") {
  std::mt19937_64 rng(21);
  const std::vector<Eigen::Vector4d> bases = quaternion_bases(rng);
  const Topology t = rigid_body();
  KdTree<13> tree(t);
  for (int i = 0; i < 5000; ++i) tree.add(Eigen::Matrix<double, 13, 1>(random_state(t, rng, bases)));
  std::vector<Eigen::Matrix<double, 13, 1>> queries;
  for (int i = 0; i < 100; ++i) queries.emplace_back(random_state(t, rng, bases));
  std::vector<Neighbor> out;
  out.reserve(5000);
  const long before = allocations.load();
  double sum = 0;
  for (const auto& q : queries) {
    sum += tree.nearest(q).distance;
    tree.k_nearest(q, 10, out);
    sum += out.back().distance;
    tree.within_radius(q, 1.0, out);
    sum += static_cast<double>(out.size());
  }
  CHECK(allocations.load() - before == 0);
  CHECK(std::isfinite(sum));
}
#endif
