// 2-D worlds: contact and clearance against hand-computed geometry, against an independent
// brute-force implementation of planar distances (no FCL) over all obstacles, and against FCL's
// own narrow phase on the prisms (World2D's planar closed forms replaced it).
#include <catch2/catch.hpp>

#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/convex.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/collision_object.h>
#include <fcl/narrowphase/distance.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <random>
#include <thread>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

#include "collision/fcl_solids.hpp"
#include "kinoplan/collision/shapes.hpp"
#include "kinoplan/collision/world.hpp"
#include "kinoplan/core/errors.hpp"

using kinoplan::collision::Circle;
using kinoplan::collision::Footprint;
using kinoplan::collision::OrientedBox;
using kinoplan::collision::Polygon;
using kinoplan::collision::World2D;
using V2 = Eigen::Vector2d;
using Outline = std::vector<V2>;

namespace {

constexpr double pi = 3.14159265358979323846;
// World2D's planar closed forms are exact up to rounding: against hand-computed distances and the
// FCL-free brute force below they are compared at 1e-12 (measured: at most about 4e-15). FCL's GJK
// (libccd), the reference of the FCL test below, is asked for a distance tolerance of 1e-10 (its
// default 1e-6 gave errors up to 5e-5) and comes within about 5e-9: that comparison uses 1e-8.
constexpr double exact_tol = 1e-12;
constexpr double gjk_tol = 1e-8;

// Catch's Approx(x).margin(m) also keeps its default relative epsilon (about 1.2e-5 |x|), which
// would pass errors far above m: every comparison here is |value - x| <= m, nothing else.
Approx near(double value, double margin) { return Approx(value).epsilon(0.0).margin(margin); }

// ---- independent planar geometry (brute force, no FCL) -----------------------------------------
double cross(const V2& a, const V2& b) { return a.x() * b.y() - a.y() * b.x(); }

double point_segment(const V2& p, const V2& a, const V2& b) {
  const V2 ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return (p - (a + t * ab)).norm();
}

bool segments_cross(const V2& a, const V2& b, const V2& c, const V2& d) {
  const double o1 = cross(b - a, c - a), o2 = cross(b - a, d - a);
  const double o3 = cross(d - c, a - c), o4 = cross(d - c, b - c);
  return o1 * o2 < 0 && o3 * o4 < 0;
}

/// Even-odd rule: works for any simple polygon.
bool inside(const V2& p, const Outline& poly) {
  bool in = false;
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const V2 &a = poly[i], &b = poly[j];
    if ((a.y() > p.y()) != (b.y() > p.y()) &&
        p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x())
      in = !in;
  }
  return in;
}

double point_outline(const V2& p, const Outline& poly) {
  double d = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < poly.size(); ++i) d = std::min(d, point_segment(p, poly[i], poly[(i + 1) % poly.size()]));
  return d;
}

struct Disc {
  V2 c;
  double r;
};
using Region = std::variant<Disc, Outline>;

/// Planar distance of two regions (simple polygons, convex or not, and discs); 0 on overlap.
double distance(const Region& A, const Region& B) {
  if (const auto* a = std::get_if<Disc>(&A)) {
    if (const auto* b = std::get_if<Disc>(&B)) return std::max(0.0, (a->c - b->c).norm() - a->r - b->r);
    const auto& q = std::get<Outline>(B);
    return inside(a->c, q) ? 0.0 : std::max(0.0, point_outline(a->c, q) - a->r);
  }
  if (std::holds_alternative<Disc>(B)) return distance(B, A);
  const auto& p = std::get<Outline>(A);
  const auto& q = std::get<Outline>(B);
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = 0; j < q.size(); ++j)
      if (segments_cross(p[i], p[(i + 1) % p.size()], q[j], q[(j + 1) % q.size()])) return 0.0;
  if (inside(p[0], q) || inside(q[0], p)) return 0.0;
  // Disjoint polygons: the nearest pair is a vertex of one and an edge of the other.
  double d = std::numeric_limits<double>::infinity();
  for (const auto& v : p) d = std::min(d, point_outline(v, q));
  for (const auto& v : q) d = std::min(d, point_outline(v, p));
  return d;
}

V2 place(const V2& local, const Eigen::Vector3d& pose) {
  const double c = std::cos(pose.z()), s = std::sin(pose.z());
  return {pose.x() + c * local.x() - s * local.y(), pose.y() + s * local.x() + c * local.y()};
}

Region placed(const Region& robot, const Eigen::Vector3d& pose) {
  if (const auto* d = std::get_if<Disc>(&robot)) return Disc{place(d->c, pose), d->r};
  Outline out;
  for (const auto& v : std::get<Outline>(robot)) out.push_back(place(v, pose));
  return out;
}

double polygon_area(const Outline& p) {
  double a = 0;
  for (std::size_t i = 0; i < p.size(); ++i) a += cross(p[i], p[(i + 1) % p.size()]);
  return 0.5 * a;
}

bool convex_ccw(const Outline& p) {
  for (std::size_t i = 0; i < p.size(); ++i)
    if (cross(p[(i + 1) % p.size()] - p[i], p[(i + 2) % p.size()] - p[(i + 1) % p.size()]) < -1e-12) return false;
  return true;
}

const Outline u_shape = {V2(0, 0), V2(6, 0), V2(6, 6), V2(4, 6), V2(4, 2), V2(2, 2), V2(2, 6), V2(0, 6)};

}  // namespace

TEST_CASE("Circle against circle: contact and clearance equal the centre distance minus radii", "[world]") {
  World2D world;
  world.add_circle(V2(0, 0), 1.0);
  const auto robot = Footprint::circle(0.5);
  CHECK_FALSE(world.collides(robot, Eigen::Vector3d(1.6, 0, 0.3)));
  CHECK(world.clearance(robot, Eigen::Vector3d(1.6, 0, 0.3)) == near(0.1, 1e-12));
  CHECK(world.collides(robot, Eigen::Vector3d(1.4, 0, 0)));
  CHECK(world.clearance(robot, Eigen::Vector3d(1.4, 0, 0)) == 0.0);
  // Off-axis: |(3, 4)| - 1.5 = 3.5.
  CHECK(world.clearance(robot, Eigen::Vector3d(3, 4, 2.0)) == near(3.5, 1e-12));
  // A circle footprint off the robot's origin: centre at (1, 0) in the robot frame, heading pi/2
  // puts it at (x, y + 1).
  const Footprint offset(Circle(V2(1, 0), 0.5));
  CHECK(world.clearance(offset, Eigen::Vector3d(0, 2, pi / 2)) == near(1.5, 1e-12));
  // Bounding radii: the farthest footprint point from the robot's origin.
  CHECK(offset.bounding_radius() == near(1.5, 1e-12));
  CHECK(Footprint::box(V2(2, 1)).bounding_radius() == near(std::hypot(1.0, 0.5), 1e-12));
  CHECK(Footprint::polygon({V2(0, 0), V2(3, 0), V2(0, 4)}).bounding_radius() == near(4.0, 1e-12));
  CHECK(offset.piece_count() == 1);
  CHECK(world.size() == 1);
  CHECK(World2D().clearance(robot, Eigen::Vector3d::Zero()) == std::numeric_limits<double>::infinity());
}

TEST_CASE("Circle against boxes: face and corner distances", "[world]") {
  World2D world;
  world.add_box(V2(0, 0), V2(2, 1));  // [-1, 1] x [-0.5, 0.5]
  const auto robot = Footprint::circle(0.5);
  CHECK(world.clearance(robot, Eigen::Vector3d(1.7, 0, 0)) == near(0.2, exact_tol));
  CHECK_FALSE(world.collides(robot, Eigen::Vector3d(1.7, 0, 0)));
  // Nearest to the corner (1, 0.5): sqrt(0.8^2 + 0.5^2) - 0.5.
  CHECK(world.clearance(robot, Eigen::Vector3d(1.8, 1.0, 0)) == near(std::hypot(0.8, 0.5) - 0.5, exact_tol));
  CHECK(world.collides(robot, Eigen::Vector3d(0, 0.9, 0)));
  CHECK(world.clearance(robot, Eigen::Vector3d(0, 0.9, 0)) == 0.0);

  World2D rotated;  // a 2 x 2 square turned by pi/4: corner at (sqrt 2, 0)
  rotated.add_box(V2(0, 0), V2(2, 2), pi / 4);
  CHECK(rotated.clearance(robot, Eigen::Vector3d(std::sqrt(2.0) + 0.6, 0, 0)) == near(0.1, exact_tol));
  CHECK(rotated.collides(robot, Eigen::Vector3d(std::sqrt(2.0) + 0.4, 0, 0)));
  // Versus its face x + y = sqrt 2 at distance 0.3 + 0.5 along the normal (1, 1)/sqrt 2.
  const V2 p = V2(0.5, 0.5) * std::sqrt(2.0) + 0.8 * V2(1, 1).normalized();
  CHECK(rotated.clearance(robot, Eigen::Vector3d(p.x(), p.y(), 0)) == near(0.3, exact_tol));
}

TEST_CASE("Box against box with rotations", "[world]") {
  World2D world;
  world.add_box(V2(0, 0), V2(2, 2));  // [-1, 1]^2
  const auto square = Footprint::box(V2(2, 2));
  // The robot's square turned by pi/4 reaches x - sqrt 2 toward the face x = 1.
  CHECK(world.clearance(square, Eigen::Vector3d(2.5, 0, pi / 4)) == near(1.5 - std::sqrt(2.0), exact_tol));
  CHECK_FALSE(world.collides(square, Eigen::Vector3d(2.5, 0, pi / 4)));
  CHECK(world.collides(square, Eigen::Vector3d(2.3, 0, pi / 4)));
  CHECK(world.clearance(square, Eigen::Vector3d(2.3, 0, pi / 4)) == 0.0);
  // Axis-aligned at 2.3 does not touch (gap 0.3): only the rotation brings contact.
  CHECK(world.clearance(square, Eigen::Vector3d(2.3, 0, 0)) == near(0.3, exact_tol));
  // A 2 x 1 robot turned by pi/2 is 1 wide along x: gap 3 - 0.5 - 1.
  CHECK(world.clearance(Footprint::box(V2(2, 1)), Eigen::Vector3d(3, 0, pi / 2)) == near(1.5, exact_tol));
  // Corner to corner: (1.5, 1.5) against (1, 1).
  CHECK(world.clearance(Footprint::box(V2(1, 1)), Eigen::Vector3d(2, 2, 0)) == near(std::sqrt(0.5), exact_tol));
  // A rotated obstacle box: 2 x 2 at pi/4 has its corner at (3 - sqrt 2, 0) when centred at (3, 0).
  World2D diamond;
  diamond.add_box(V2(3, 0), V2(2, 2), pi / 4);
  CHECK(diamond.clearance(Footprint::box(V2(2, 2)), Eigen::Vector3d(0, 0, 0)) ==
        near(2 - std::sqrt(2.0), exact_tol));
}

TEST_CASE("Polygon against circle in both orientations", "[world]") {
  // Hypotenuse 3x + 4y = 12 with outward normal (3, 4)/5.
  const Outline ccw = {V2(0, 0), V2(4, 0), V2(0, 3)};
  const Outline cw = {V2(0, 3), V2(4, 0), V2(0, 0)};
  const V2 n = V2(3, 4) / 5.0;
  for (const auto& outline : {ccw, cw}) {
    World2D world;
    world.add_polygon(outline);
    const auto robot = Footprint::circle(0.5);
    const V2 free = V2(2, 1.5) + 0.7 * n, hit = V2(2, 1.5) + 0.3 * n;
    CHECK(world.clearance(robot, Eigen::Vector3d(free.x(), free.y(), 0)) == near(0.2, exact_tol));
    CHECK_FALSE(world.collides(robot, Eigen::Vector3d(free.x(), free.y(), 0)));
    CHECK(world.collides(robot, Eigen::Vector3d(hit.x(), hit.y(), 0)));
    CHECK(world.collides(robot, Eigen::Vector3d(1, 1, 0)));  // wholly inside
  }
  const Polygon p(cw);
  CHECK(p.area() == near(6.0, 1e-12));
  CHECK(polygon_area(p.vertices()) == near(6.0, 1e-12));  // stored counter-clockwise
}

TEST_CASE("Non-convex polygon: a robot inside the notch touches nothing", "[world]") {
  const Polygon u(u_shape);
  CHECK_FALSE(u.is_convex());
  double total = 0;
  for (const auto& piece : u.convex_pieces()) {
    CHECK(convex_ccw(piece));
    total += polygon_area(piece);
  }
  CHECK(total == near(28.0, 1e-12));  // 36 minus the 2 x 4 notch
  CHECK(u.area() == near(28.0, 1e-12));

  World2D world;
  world.add_polygon(u_shape);
  CHECK(world.size() == 1);
  CHECK(world.piece_count() == u.convex_pieces().size());
  // Notch: x in [2, 4], y in [2, 6]. A disc of radius 0.5 at (3, 4) is 0.5 from both walls.
  CHECK_FALSE(world.collides(Footprint::circle(0.5), Eigen::Vector3d(3, 4, 0)));
  CHECK(world.clearance(Footprint::circle(0.5), Eigen::Vector3d(3, 4, 0)) == near(0.5, 1e-12));
  CHECK(world.collides(Footprint::circle(1.1), Eigen::Vector3d(3, 4, 0)));
  // A 1.5 x 1 box: 0.25 from the walls; turned by pi/2, 0.5 from the walls.
  const auto box = Footprint::box(V2(1.5, 1));
  CHECK(world.clearance(box, Eigen::Vector3d(3, 4, 0)) == near(0.25, exact_tol));
  CHECK(world.clearance(box, Eigen::Vector3d(3, 4, pi / 2)) == near(0.5, exact_tol));
  // Turned by pi/4 its half-diagonal sqrt(1.5^2 + 1)/2 ~ 0.901 stays short of the walls at 1;
  // a 2.5 x 1 box does not fit.
  CHECK_FALSE(world.collides(box, Eigen::Vector3d(3, 4, pi / 4)));
  CHECK(world.collides(Footprint::box(V2(2.5, 1)), Eigen::Vector3d(3, 4, 0)));
  // The non-convex footprint: an L of outline area 3 fits in the notch.
  const auto ell = Footprint::polygon({V2(-0.5, -0.5), V2(0.5, -0.5), V2(0.5, 0), V2(0, 0), V2(0, 1), V2(-0.5, 1)});
  CHECK(ell.piece_count() == 2);
  CHECK(world.clearance(ell, Eigen::Vector3d(3, 4, 0)) == near(0.5, exact_tol));
}

TEST_CASE("Convex decomposition tiles non-convex polygons", "[world]") {
  // A comb and a star: pieces are convex, counter-clockwise, and their areas sum to the area.
  const Outline comb = {V2(0, 0), V2(7, 0), V2(7, 3), V2(6, 3), V2(6, 1), V2(5, 1), V2(5, 3), V2(4, 3),
                        V2(4, 1), V2(3, 1), V2(3, 3), V2(2, 3), V2(2, 1), V2(1, 1), V2(1, 3), V2(0, 3)};
  Outline star;
  for (int k = 0; k < 10; ++k) {
    const double r = k % 2 ? 1.0 : 2.5, a = 2 * pi * k / 10;
    star.emplace_back(r * std::cos(a), r * std::sin(a));
  }
  for (const auto& outline : {comb, star}) {
    const Polygon p(outline);
    double total = 0;
    for (const auto& piece : p.convex_pieces()) {
      CHECK(convex_ccw(piece));
      total += polygon_area(piece);
    }
    CHECK(total == near(std::abs(polygon_area(outline)), 1e-12));
    CHECK(p.convex_pieces().size() < outline.size() - 2);  // fewer than the triangles
  }
  // Collinear vertices are dropped; a convex outline is one piece.
  const Polygon square({V2(0, 0), V2(1, 0), V2(2, 0), V2(2, 2), V2(0, 2)});
  CHECK(square.is_convex());
  CHECK(square.vertices().size() == 4);
}

TEST_CASE("A 100-obstacle random world agrees with brute force over all obstacles", "[world]") {
  std::mt19937 rng(20261214);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  World2D world;
  std::vector<World2D> singles;  // one world per obstacle: brute force with the same narrow phase
  std::vector<Region> regions;   // the same obstacles for the FCL-free planar distances
  for (int i = 0; i < 100; ++i) {
    const V2 c(20 * u(rng), 20 * u(rng));
    World2D single;
    switch (i % 4) {
      case 0: {
        const double r = 0.2 + 0.6 * u(rng);
        world.add_circle(c, r);
        single.add_circle(c, r);
        regions.emplace_back(Disc{c, r});
        break;
      }
      case 1: {
        const OrientedBox b(c, V2(0.3 + 1.2 * u(rng), 0.3 + 1.2 * u(rng)), 2 * pi * u(rng));
        world.add_box(b);
        single.add_box(b);
        regions.emplace_back(b.corners());
        break;
      }
      case 2: {  // convex: points on a circle at sorted random angles
        std::vector<double> angles;
        for (int k = 0; k < 5; ++k) angles.push_back(2 * pi * u(rng));
        std::sort(angles.begin(), angles.end());
        const double r = 0.3 + 0.7 * u(rng);
        Outline p;
        for (double a : angles) p.push_back(c + r * V2(std::cos(a), std::sin(a)));
        if (std::abs(polygon_area(p)) < 0.05) p = {c, c + V2(r, 0), c + V2(0, r)};
        world.add_polygon(p);
        single.add_polygon(p);
        regions.emplace_back(p);
        break;
      }
      default: {  // a non-convex star, randomly scaled and turned
        const double r = 0.4 + 0.6 * u(rng), turn = 2 * pi * u(rng);
        Outline p;
        for (int k = 0; k < 8; ++k) {
          const double rk = (k % 2 ? 0.4 : 1.0) * r, a = turn + 2 * pi * k / 8;
          p.push_back(c + rk * V2(std::cos(a), std::sin(a)));
        }
        world.add_polygon(p);
        single.add_polygon(p);
        regions.emplace_back(p);
      }
    }
    singles.push_back(std::move(single));
  }
  REQUIRE(world.size() == 100);

  struct Robot {
    Footprint footprint;
    Region region;
  };
  const Outline ell = {V2(-0.6, -0.3), V2(0.6, -0.3), V2(0.6, 0), V2(0, 0), V2(0, 0.5), V2(-0.6, 0.5)};
  const std::vector<Robot> robots = {
      {Footprint::circle(0.4), Disc{V2(0, 0), 0.4}},
      {Footprint::box(V2(1.2, 0.6)), OrientedBox(V2(0, 0), V2(1.2, 0.6)).corners()},
      {Footprint::polygon(ell), ell}};
  int hits = 0, misses = 0;
  double worst = 0.0;
  for (const auto& robot : robots)
    for (int trial = 0; trial < 300; ++trial) {
      const Eigen::Vector3d pose(-1 + 22 * u(rng), -1 + 22 * u(rng), -pi + 2 * pi * u(rng));
      const bool hit = world.collides(robot.footprint, pose);
      const double clearance = world.clearance(robot.footprint, pose);
      bool any = false;
      double nearest = std::numeric_limits<double>::infinity(), exact = nearest;
      const Region body = placed(robot.region, pose);
      for (std::size_t i = 0; i < singles.size(); ++i) {
        any = any || singles[i].collides(robot.footprint, pose);
        nearest = std::min(nearest, singles[i].clearance(robot.footprint, pose));
        exact = std::min(exact, distance(body, regions[i]));
      }
      // The broad phase misses nothing: same answer as asking every obstacle.
      REQUIRE(hit == any);
      REQUIRE(clearance == near(nearest, 1e-12));
      // And the planar geometry is right (random poses avoid grazing contact almost surely).
      REQUIRE(hit == (exact == 0.0));
      REQUIRE(clearance == near(exact, exact_tol));
      worst = std::max(worst, std::abs(clearance - exact));
      (hit ? hits : misses)++;
    }
  // Both outcomes well represented, so the comparison is not vacuous.
  CHECK(hits > 100);
  CHECK(misses > 100);
  INFO("largest clearance error " << worst);  // measured: about 4e-15
  CHECK(worst <= exact_tol);
}

TEST_CASE("Concurrent const queries give the sequential answers", "[world]") {
  World2D world;
  for (int i = 0; i < 10; ++i) {
    world.add_circle(V2(2.0 * i, 0), 0.5);
    world.add_box(V2(2.0 * i, 3), V2(1, 0.5), 0.1 * i);
    world.add_polygon(u_shape);
  }
  const auto robot = Footprint::box(V2(0.8, 0.4));
  std::vector<Eigen::Vector3d> poses;
  for (int i = 0; i < 400; ++i) poses.emplace_back(0.05 * i, 0.01 * i, 0.03 * i);
  std::vector<double> expected;
  for (const auto& q : poses) expected.push_back(world.clearance(robot, q) + (world.collides(robot, q) ? 1e6 : 0.0));
  std::vector<double> got[2];
  std::vector<std::thread> threads;
  for (int t = 0; t < 2; ++t)
    threads.emplace_back([&, t] {
      for (const auto& q : poses) got[t].push_back(world.clearance(robot, q) + (world.collides(robot, q) ? 1e6 : 0.0));
    });
  for (auto& th : threads) th.join();
  CHECK(got[0] == expected);
  CHECK(got[1] == expected);
}

TEST_CASE("Bad shapes and poses throw naming the field", "[world]") {
  using Catch::Contains;
  using E = kinoplan::invalid_argument;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_AS(Circle(V2(0, 0), -1.0), E);
  CHECK_THROWS_WITH(Circle(V2(0, 0), -1.0), Contains("Circle: radius must be positive"));
  CHECK_THROWS_WITH(Circle(V2(nan, 0), 1.0), Contains("Circle: center must be finite"));
  CHECK_THROWS_WITH(OrientedBox(V2(0, 0), V2(1, 0)), Contains("OrientedBox: size must be positive and finite, entry 1"));
  CHECK_THROWS_WITH(OrientedBox(V2(0, 0), V2(1, 1), std::numeric_limits<double>::infinity()),
                    Contains("OrientedBox: angle must be finite"));
  CHECK_THROWS_AS(Polygon({V2(0, 0), V2(1, 0)}), E);
  CHECK_THROWS_WITH(Polygon({V2(0, 0), V2(1, 0)}), Contains("Polygon: vertices must have at least 3 points, got 2"));
  CHECK_THROWS_WITH(Polygon({V2(0, 0), V2(1, nan), V2(0, 1)}), Contains("Polygon: vertices must be finite, vertex 1"));
  CHECK_THROWS_WITH(Polygon({V2(0, 0), V2(1, 1), V2(2, 2)}), Contains("Polygon: vertices span zero area"));
  CHECK_THROWS_WITH(Polygon({V2(0, 0), V2(1, 0), V2(1, 0), V2(0, 1)}), Contains("Polygon: vertices 1 and 2 coincide"));
  // A bow tie (edges 0 and 2 cross) and a spike folding back onto its own edge.
  CHECK_THROWS_WITH(Polygon({V2(0, 0), V2(2, 2), V2(2, 0), V2(0, 1)}), Contains("Polygon: vertices outline is self-intersecting"));
  CHECK_THROWS_WITH(Polygon({V2(0, 0), V2(2, 0), V2(1, 0), V2(0, 2)}), Contains("self-intersecting"));
  // A vertex touching another edge.
  CHECK_THROWS_WITH(Polygon({V2(0, 0), V2(4, 0), V2(4, 4), V2(2, 0.0), V2(0, 4)}), Contains("self-intersecting"));
  World2D world;
  CHECK_THROWS_WITH(world.add_circle(V2(0, 0), 0.0), Contains("Circle: radius"));
  CHECK_THROWS_WITH(world.add_box(V2(0, 0), V2(-1, 1)), Contains("OrientedBox: size"));
  CHECK_THROWS_WITH(world.add_polygon({V2(0, 0), V2(1, 1)}), Contains("Polygon: vertices"));
  CHECK(world.size() == 0);
  CHECK_THROWS_WITH(world.collides(Footprint::circle(1), Eigen::Vector3d(0, nan, 0)), Contains("World2D::collides: pose must be finite"));
  CHECK_THROWS_WITH(world.clearance(Footprint::circle(1), Eigen::Vector3d(0, 0, nan)), Contains("World2D::clearance: pose must be finite"));
  CHECK_THROWS_WITH(Footprint::circle(-2), Contains("Circle: radius"));
  CHECK_THROWS_WITH(Footprint::box(V2(0, 1)), Contains("OrientedBox: size"));
}

namespace {

// ---- FCL's answer on the same solids (world.hpp: a disc is a sphere, a box an FCL box of height
// 2, a convex piece a prism over z in [-1, 1]) ---------------------------------------------------
using kinoplan::collision::fcl_solids::planar_transform;
fcl::Transform3d planar_tf(const V2& p, double angle) { return planar_transform(p, angle); }

using FclSolids = std::vector<std::pair<std::shared_ptr<fcl::CollisionGeometryd>, fcl::Transform3d>>;

// The solids World2D registers in FCL's tree (src/collision/fcl_solids.hpp); only the narrow phase
// differs: FCL's GJK here, World2D's planar closed forms there.
FclSolids fcl_solids(const kinoplan::collision::Shape2D& shape) {
  FclSolids out;
  for (const auto& solid : kinoplan::collision::fcl_solids::solids(shape)) out.emplace_back(solid.geometry, solid.local);
  return out;
}

struct FclAnswer {
  bool collides = false;
  double distance = std::numeric_limits<double>::infinity();
};

/// fcl::collide and fcl::distance over every pair of pieces (no broad phase).
FclAnswer fcl_answer(const FclSolids& robot, const Eigen::Vector3d& pose, const FclSolids& obstacle) {
  FclAnswer a;
  const fcl::Transform3d placed = planar_tf(pose.head<2>(), pose.z());
  for (const auto& [rg, rt] : robot)
    for (const auto& [og, ot] : obstacle) {
      const fcl::CollisionObjectd r(rg, placed * rt), o(og, ot);
      fcl::CollisionRequestd creq;
      fcl::CollisionResultd cres;
      a.collides = a.collides || fcl::collide(&r, &o, creq, cres) > 0;
      fcl::DistanceRequestd dreq;
      dreq.distance_tolerance = 1e-10;
      fcl::DistanceResultd dres;
      fcl::distance(&r, &o, dreq, dres);
      a.distance = std::min(a.distance, std::max(0.0, dres.min_distance));
    }
  return a;
}

kinoplan::collision::Shape2D random_shape(std::mt19937& rng, int kind, const V2& c) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  switch (kind) {
    case 0: return Circle(c, 0.2 + 0.8 * u(rng));
    case 1: return OrientedBox(c, V2(0.2 + 1.5 * u(rng), 0.2 + 1.5 * u(rng)), 2 * pi * u(rng));
    case 2: {  // convex: points on an ellipse at sorted random angles
      std::vector<double> angles;
      const int n = 3 + static_cast<int>(6 * u(rng));
      for (int k = 0; k < n; ++k) angles.push_back(2 * pi * (k + 0.8 * u(rng)) / n);
      const double rx = 0.3 + u(rng), ry = 0.3 + u(rng);
      Outline p;
      for (double a : angles) p.push_back(c + V2(rx * std::cos(a), ry * std::sin(a)));
      return Polygon(p);
    }
    default: {  // non-convex star
      const double r = 0.4 + 0.8 * u(rng), turn = 2 * pi * u(rng);
      Outline p;
      for (int k = 0; k < 10; ++k) {
        const double rk = (k % 2 ? 0.3 + 0.4 * u(rng) : 1.0) * r, a = turn + 2 * pi * k / 10;
        p.push_back(c + rk * V2(std::cos(a), std::sin(a)));
      }
      return Polygon(p);
    }
  }
}

}  // namespace

TEST_CASE("The planar narrow phase agrees with FCL on random pairs of every shape kind", "[world]") {
  // Every robot kind (disc, box, convex polygon, non-convex polygon; centred off the robot's
  // origin) against every obstacle kind, at random poses near contact: contact equals FCL's
  // fcl::collide on the prisms, clearance FCL's fcl::distance (GJK at 1e-10).
  std::mt19937 rng(20261216);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int hits = 0, misses = 0;
  double worst = 0.0;
  for (int robot_kind = 0; robot_kind < 4; ++robot_kind)
    for (int obstacle_kind = 0; obstacle_kind < 4; ++obstacle_kind)
      for (int trial = 0; trial < 150; ++trial) {
        const auto robot_shape = random_shape(rng, robot_kind, V2(0.5 * u(rng), 0.3 * u(rng)));
        const auto obstacle = random_shape(rng, obstacle_kind, V2(10 * u(rng), 10 * u(rng)));
        const Footprint footprint = std::visit([](const auto& s) { return Footprint(s); }, robot_shape);
        World2D world;
        world.add(obstacle);
        const V2 target = std::visit(
            [](const auto& s) -> V2 {
              if constexpr (std::is_same_v<std::decay_t<decltype(s)>, Polygon>) return s.vertices()[0];
              else return s.center();
            },
            obstacle);
        // Poses within about 2.5 of the obstacle: contact and near misses both frequent.
        const Eigen::Vector3d pose(target.x() - 2 + 4 * u(rng), target.y() - 2 + 4 * u(rng), -pi + 2 * pi * u(rng));
        const FclAnswer fcl = fcl_answer(fcl_solids(robot_shape), pose, fcl_solids(obstacle));
        const bool hit = world.collides(footprint, pose);
        const double clearance = world.clearance(footprint, pose);
        INFO("robot kind " << robot_kind << " obstacle kind " << obstacle_kind << " trial " << trial);
        REQUIRE(hit == fcl.collides);  // random poses: no grazing contact, almost surely
        REQUIRE(hit == (clearance == 0.0));
        REQUIRE(clearance == near(fcl.distance, gjk_tol));
        worst = std::max(worst, std::abs(clearance - fcl.distance));
        (hit ? hits : misses)++;
      }
  CHECK(hits > 600);
  CHECK(misses > 600);
  INFO("largest clearance difference to FCL " << worst);
  CHECK(worst <= gjk_tol);
}

TEST_CASE("Touching shapes: contact at zero gap and clearance exact", "[world]") {
  // Closed forms at gaps 0 and +-1e-9: a unit square robot beside the square [-1, 1]^2, a disc
  // beside a polygon edge, and a disc beside a disc.
  World2D world;
  world.add_box(V2(0, 0), V2(2, 2));
  const auto square = Footprint::box(V2(1, 1));
  for (const double gap : {1e-9, 1e-6, 0.25}) {
    CHECK_FALSE(world.collides(square, Eigen::Vector3d(1.5 + gap, 0.3, 0)));
    CHECK(world.clearance(square, Eigen::Vector3d(1.5 + gap, 0.3, 0)) == near(gap, 1e-15));
    CHECK(world.collides(square, Eigen::Vector3d(1.5 - gap, 0.3, 0)));
  }
  World2D tri;
  tri.add_polygon({V2(0, 0), V2(4, 0), V2(0, 3)});
  const V2 n = V2(3, 4) / 5.0, foot = V2(2, 1.5);
  for (const double gap : {1e-9, 0.1}) {
    const V2 p = foot + (0.5 + gap) * n;
    CHECK_FALSE(tri.collides(Footprint::circle(0.5), Eigen::Vector3d(p.x(), p.y(), 1.0)));
    CHECK(tri.clearance(Footprint::circle(0.5), Eigen::Vector3d(p.x(), p.y(), 1.0)) == near(gap, 1e-14));
    const V2 q = foot + (0.5 - gap) * n;
    CHECK(tri.collides(Footprint::circle(0.5), Eigen::Vector3d(q.x(), q.y(), 1.0)));
  }
  // Vertex to vertex: the robot square at (2, 2) has its corner at (1.5, 1.5), the obstacle at (1, 1).
  CHECK(world.clearance(square, Eigen::Vector3d(2, 2, 0)) == near(std::sqrt(0.5), 1e-14));
}

TEST_CASE("A world too large for the flat scan gives the flat scan's answers", "[world]") {
  // Above World2D's flat-scan limit (1024 pieces) collision queries descend FCL's tree instead:
  // the answers must equal those of the same obstacles asked one world each.
  std::mt19937 rng(20261217);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  World2D world;
  std::vector<World2D> singles;
  for (int i = 0; i < 1300; ++i) {
    const auto shape = random_shape(rng, i % 3, V2(60 * u(rng), 60 * u(rng)));  // discs, boxes, convex
    world.add(shape);
    singles.emplace_back().add(shape);
  }
  REQUIRE(world.piece_count() > 1024);
  const auto robot = Footprint::polygon({V2(-0.6, -0.3), V2(0.6, -0.3), V2(0.6, 0), V2(0, 0), V2(0, 0.5), V2(-0.6, 0.5)});
  int hits = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const Eigen::Vector3d pose(60 * u(rng), 60 * u(rng), -pi + 2 * pi * u(rng));
    bool any = false;
    double nearest = std::numeric_limits<double>::infinity();
    for (const auto& single : singles) {
      any = any || single.collides(robot, pose);
      nearest = std::min(nearest, single.clearance(robot, pose));
    }
    REQUIRE(world.collides(robot, pose) == any);
    REQUIRE(world.clearance(robot, pose) == near(nearest, 1e-12));
    hits += any;
  }
  CHECK(hits > 30);
  CHECK(hits < 270);
}

TEST_CASE("Polygon distances by a separating axis and by vertex-edge pairs", "[world]") {
  // World2D takes the largest separating-axis gap when the vertex attaining it projects onto the
  // edge of that axis, and otherwise the vertex-edge minimum: both paths against hand-computed
  // distances. A 4.4 x 1.8 car beside a wall (the top face of a 33.6 x 1 box at y = 0):
  World2D wall;
  wall.add_box(V2(16.8, -0.5), V2(33.6, 1.0), 0.0);
  const Footprint car = Footprint::box(V2(4.4, 1.8));
  CHECK(wall.clearance(car, Eigen::Vector3d(10, 0.9 + 0.3, 0)) == near(0.3, exact_tol));  // face to face
  const double turn = 0.3;  // a corner on the face: the lowest corner (-2.2, -0.9) turned, at y = 2
  CHECK(wall.clearance(car, Eigen::Vector3d(10, 2.0, turn)) ==
        near(2.0 + std::sin(turn) * -2.2 + std::cos(turn) * -0.9, exact_tol));
  // The car's corner against the wall's corner (the wall ends at x = 33.6, top at y = 0): the
  // wall's face normal gives a gap of 0.5 but the foot misses the face; the distance is |(1, 0.5)|.
  CHECK(wall.clearance(car, Eigen::Vector3d(33.6 + 1 + 2.2, 0.5 + 0.9, 0)) == near(std::sqrt(1.25), exact_tol));
  // Corner to corner of 2 x 2 squares centred at (0, 0) and (3, 4): axis gaps 1 and 2, distance
  // sqrt 5; the robot turned by pi / 4 under the square, corner (2, 1 + sqrt 2) to corner (2, 3).
  World2D square;
  square.add_box(V2(3, 4), V2(2, 2), 0.0);
  const Footprint unit = Footprint::box(V2(2, 2));
  CHECK(square.clearance(unit, Eigen::Vector3d::Zero()) == near(std::sqrt(5.0), exact_tol));
  CHECK(square.clearance(unit, Eigen::Vector3d(2, 1, pi / 4)) == near(2 - std::sqrt(2.0), exact_tol));
  // The obstacle's corner against the robot's face (the robot's normal is the axis): a square
  // turned by pi / 4 whose lowest corner is 0.5 above the top face y = 1.
  World2D diamond;
  diamond.add_box(V2(0, 1.5 + std::sqrt(2.0)), V2(2, 2), pi / 4);
  CHECK(diamond.clearance(unit, Eigen::Vector3d::Zero()) == near(0.5, exact_tol));
  CHECK(diamond.clearance(unit, Eigen::Vector3d(0.3, 0, 0)) == near(0.5, exact_tol));
}
