// Occupancy grids (collision/occupancy.hpp), motion-primitive sets (planners/primitives.hpp) and
// the search on their lattice (planners/primitive_lattice.hpp), checked against independent
// answers: the distance transform against brute force, footprint checks against World2D's
// narrow phase on the same cells as boxes, primitive ends against the curves' own endpoints and
// Dubins / Reeds-Shepp distances, A* against Dijkstra (no heuristic) on the same lattice, and every
// planned pose re-checked by World2D.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "kinoplan/collision/occupancy.hpp"
#include "kinoplan/collision/world.hpp"
#include "kinoplan/curves/dubins.hpp"
#include "kinoplan/curves/reeds_shepp.hpp"
#include "kinoplan/planners/primitive_lattice.hpp"
#include "kinoplan/planners/primitives.hpp"

using kinoplan::collision::Footprint;
using kinoplan::collision::OccupancyGrid;
using kinoplan::collision::World2D;
using kinoplan::planners::LatticeQueryOptions;
using kinoplan::planners::PrimitiveLattice;
using kinoplan::planners::PrimitiveOptions;
using kinoplan::planners::PrimitiveSet;
using Catch::Matchers::Contains;

namespace {

OccupancyGrid random_grid(int w, int h, double r, double density, unsigned seed) {
  std::mt19937 rng(seed);
  std::bernoulli_distribution occupied(density);
  std::vector<std::uint8_t> cells(static_cast<std::size_t>(w * h));
  for (auto& c : cells) c = occupied(rng) ? 1 : 0;
  return OccupancyGrid(w, h, r, Eigen::Vector2d(-1.0, 2.0), std::move(cells));
}

// The occupied cells (and a ring of cells around the map, the outside) as boxes of a World2D.
void add_cells(const OccupancyGrid& grid, World2D& world) {
  const double r = grid.resolution();
  for (int j = -1; j <= grid.height(); ++j)
    for (int i = -1; i <= grid.width(); ++i)
      if (grid.occupied(i, j)) world.add_box(grid.cell_center(i, j), Eigen::Vector2d(r, r));
}

Footprint car_footprint() {
  // A 1.2 x 0.6 rectangle, reference point 0.3 from the rear.
  return Footprint::polygon({{-0.3, -0.3}, {0.9, -0.3}, {0.9, 0.3}, {-0.3, 0.3}});
}

PrimitiveSet small_set(bool reverse) {
  PrimitiveOptions o;
  o.headings = 16;
  o.resolution = 0.1;
  o.turning_radius = 0.5;
  o.reverse = reverse;
  return PrimitiveSet::generate(o);
}

std::filesystem::path temp_file(const std::string& name) {
  return std::filesystem::temp_directory_path() / ("kinoplan_test_" + name);
}

}  // namespace

TEST_CASE("OccupancyGrid's clearance is the exact distance transform (brute force)", "[occupancy]") {
  const OccupancyGrid grid = random_grid(23, 17, 0.25, 0.08, 3);
  for (int j = 0; j < grid.height(); ++j)
    for (int i = 0; i < grid.width(); ++i) {
      double best = std::numeric_limits<double>::infinity();
      for (int b = -1; b <= grid.height(); ++b)
        for (int a = -1; a <= grid.width(); ++a)
          if (grid.occupied(a, b)) best = std::min(best, 0.25 * std::hypot(a - i, b - j));
      INFO("cell " << i << ", " << j);
      CHECK(grid.clearance(i, j) == Approx(best).epsilon(1e-6));
    }
}

TEST_CASE("OccupancyGrid's row counts match brute force, outside cells included", "[occupancy]") {
  const OccupancyGrid grid = random_grid(19, 11, 0.1, 0.3, 5);
  for (int j = -2; j <= grid.height() + 1; ++j)
    for (int i0 = -3; i0 <= grid.width() + 2; ++i0)
      for (int i1 = i0 - 1; i1 <= grid.width() + 3; ++i1) {
        int want = 0;
        for (int i = i0; i <= i1; ++i) want += grid.occupied(i, j) ? 1 : 0;
        REQUIRE(grid.occupied_in_row(j, i0, i1) == want);
      }
}

TEST_CASE("footprint_free agrees with World2D on the occupied cells as boxes", "[occupancy]") {
  const OccupancyGrid grid = random_grid(40, 30, 0.1, 0.02, 7);
  World2D world;
  add_cells(grid, world);
  const std::vector<Footprint> footprints = {car_footprint(), Footprint::circle(0.27),
                                             Footprint::polygon({{0.0, 0.0}, {0.5, -0.2}, {0.6, 0.3}, {0.2, 0.5}, {-0.2, 0.2}})};
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> ux(-1.0, 3.0), uy(2.0, 5.0), ut(-std::numbers::pi, std::numbers::pi);
  int free = 0, blocked = 0;
  for (const Footprint& f : footprints) {
    const auto pieces = kinoplan::collision::convex_pieces(f.shape());
    for (int n = 0; n < 1500; ++n) {
      const Eigen::Vector3d pose(ux(rng), uy(rng), ut(rng));
      const bool ours = grid.footprint_free(pieces, pose);
      // Touching a cell's boundary is measure zero; the world's answer with a tiny clearance decides.
      const bool theirs = !world.collides(f, pose);
      if (ours != theirs) {
        INFO("pose " << pose.transpose() << " clearance " << world.clearance(f, pose));
        CHECK(world.clearance(f, pose) < 1e-9);
      }
      (ours ? free : blocked)++;
    }
  }
  CHECK(free > 500);
  CHECK(blocked > 500);
}

TEST_CASE("OccupancyGrid::from_world marks exactly the cells whose squares meet an obstacle", "[occupancy]") {
  World2D world;
  world.add_circle(Eigen::Vector2d(1.0, 1.0), 0.37);
  world.add_box(Eigen::Vector2d(2.5, 0.8), Eigen::Vector2d(0.9, 0.3), 0.4);
  world.add_polygon({{0.2, 2.0}, {1.5, 2.1}, {0.9, 2.4}, {1.2, 2.9}, {0.1, 2.7}});
  const OccupancyGrid grid = OccupancyGrid::from_world(world, Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(3.2, 3.1), 0.1);
  CHECK(grid.width() == 32);
  CHECK(grid.height() == 31);
  const Footprint cell = Footprint::box(Eigen::Vector2d(0.1, 0.1));
  int occupied = 0;
  for (int j = 0; j < grid.height(); ++j)
    for (int i = 0; i < grid.width(); ++i) {
      const Eigen::Vector2d c = grid.cell_center(i, j);
      const bool meets = world.collides(cell, Eigen::Vector3d(c.x(), c.y(), 0.0));
      if (meets != grid.occupied(i, j)) {
        INFO("cell " << i << ", " << j);
        CHECK(world.clearance(cell, Eigen::Vector3d(c.x(), c.y(), 0.0)) < 1e-9);
      }
      occupied += grid.occupied(i, j);
    }
  CHECK(occupied > 50);
}

TEST_CASE("OccupancyGrid::load_pgm reads ROS map_server images", "[occupancy]") {
  const auto path = temp_file("map.pgm");
  {
    std::ofstream out(path, std::ios::binary);
    out << "P5\n# a comment\n3 2\n255\n";
    const unsigned char pixels[] = {254, 0, 205, 254, 254, 10};  // top row first
    out.write(reinterpret_cast<const char*>(pixels), sizeof pixels);
  }
  const OccupancyGrid grid = OccupancyGrid::load_pgm(path, 0.05, Eigen::Vector2d(1.0, 2.0));
  CHECK(grid.width() == 3);
  CHECK(grid.height() == 2);
  // Bottom row (the image's second): free, free, occupied; top row: free, occupied, unknown.
  CHECK_FALSE(grid.occupied(0, 0));
  CHECK_FALSE(grid.occupied(1, 0));
  CHECK(grid.occupied(2, 0));
  CHECK_FALSE(grid.occupied(0, 1));
  CHECK(grid.occupied(1, 1));
  CHECK(grid.occupied(2, 1));
  {
    std::ofstream out(path);
    out << "P6\n3 2\n255\n";
  }
  CHECK_THROWS_WITH(OccupancyGrid::load_pgm(path, 0.05), Contains("not a PGM image"));
  {
    std::ofstream out(path, std::ios::binary);
    out << "P5\n3 2\n255\n\x01\x02";
  }
  CHECK_THROWS_WITH(OccupancyGrid::load_pgm(path, 0.05), Contains("ends before pixel 2"));
  CHECK_THROWS_WITH(OccupancyGrid::load_pgm(path, -1.0), Contains("resolution must be positive"));
  std::filesystem::remove(path);
}

TEST_CASE("OccupancyGrid rejects bad input", "[occupancy][errors]") {
  CHECK_THROWS_WITH(OccupancyGrid(0, 5, 0.1), Contains("width and height must be >= 1"));
  CHECK_THROWS_WITH(OccupancyGrid(4, 5, 0.0), Contains("resolution must be positive"));
  CHECK_THROWS_WITH(OccupancyGrid(4, 5, 0.1, Eigen::Vector2d(std::nan(""), 0.0)), Contains("origin must be finite"));
  CHECK_THROWS_WITH(OccupancyGrid(4, 5, 0.1, Eigen::Vector2d::Zero(), std::vector<std::uint8_t>(19)),
                    Contains("occupied has 19 entries"));
}

TEST_CASE("generated primitives end on the lattice, are shortest curves, and are symmetric", "[primitives]") {
  for (const bool reverse : {false, true}) {
    const PrimitiveSet set = small_set(reverse);
    REQUIRE(set.headings() == 16);
    const double r = set.resolution(), rho = set.turning_radius();
    for (int k = 0; k < 16; ++k) {
      const auto& list = set.from(k);
      REQUIRE(list.size() >= 3);
      for (const auto& p : list) {
        REQUIRE(p.curve);
        const Eigen::Vector3d start(0.0, 0.0, set.heading_angle(k));
        const Eigen::Vector3d end(p.offset.x() * r, p.offset.y() * r, set.heading_angle(p.end_heading));
        const Eigen::Vector3d reached = p.curve->endpoint();
        CHECK((reached.head<2>() - end.head<2>()).norm() < 1e-9);
        CHECK(std::abs(std::remainder(reached.z() - end.z(), 2.0 * std::numbers::pi)) < 1e-9);
        CHECK(p.length == Approx(p.curve->length()).epsilon(1e-12));
        // A forward primitive is the shortest Dubins path between its ends; a backward one is
        // never shorter than the Reeds-Shepp distance.
        if (!p.reverse) {
          CHECK(p.length == Approx(kinoplan::curves::dubins_distance(start, end, rho)).epsilon(1e-9));
          CHECK(p.cost == p.length);
        } else {
          CHECK(p.length >= kinoplan::curves::reeds_shepp_distance(start, end, rho) - 1e-9);
          CHECK(p.cost == Approx(2.0 * p.length));
        }
        // The poses are the curve's, at most r / 2 apart.
        for (std::size_t i = 1; i < p.poses.size(); ++i)
          CHECK((p.poses[i].head<2>() - p.poses[i - 1].head<2>()).norm() <= 0.5 * r + 1e-12);
      }
      // Quarter turns: the primitives of k + 4 are those of k rotated.
      const auto& turned = set.from((k + 4) % 16);
      REQUIRE(turned.size() == list.size());
      for (std::size_t n = 0; n < list.size(); ++n) {
        CHECK(turned[n].offset == Eigen::Vector2i(-list[n].offset.y(), list[n].offset.x()));
        CHECK(turned[n].end_heading == (list[n].end_heading + 4) % 16);
        CHECK(turned[n].length == Approx(list[n].length).epsilon(1e-12));
      }
    }
    const std::size_t forward = reverse ? set.size() / 2 : set.size();
    CHECK(forward == 16 * set.from(0).size() / (reverse ? 2 : 1));
  }
}

TEST_CASE("primitive sets survive save and load; foreign or malformed files are refused", "[primitives]") {
  const PrimitiveSet set = small_set(true);
  const auto path = temp_file("set.mprim");
  set.save(path);
  const PrimitiveSet back = PrimitiveSet::load(path);
  CHECK(back.headings() == set.headings());
  CHECK(back.resolution() == set.resolution());
  CHECK(back.turning_radius() == set.turning_radius());
  CHECK(back.reverse());
  REQUIRE(back.size() == set.size());
  for (int k = 0; k < 16; ++k)
    for (std::size_t n = 0; n < set.from(k).size(); ++n) {
      const auto& a = set.from(k)[n];
      const auto& b = back.from(k)[n];
      CHECK(a.offset == b.offset);
      CHECK(a.end_heading == b.end_heading);
      CHECK(a.reverse == b.reverse);
      CHECK(a.cost == b.cost);
      REQUIRE(b.curve);
      CHECK((a.curve->endpoint() - b.curve->endpoint()).norm() < 1e-12);
    }

  // The same file claiming another heading count: its poses no longer fit.
  std::string text;
  {
    std::ifstream in(path);
    text.assign(std::istreambuf_iterator<char>(in), {});
  }
  const auto rewrite = [&](const std::string& from, const std::string& to) {
    std::string t = text;
    t.replace(t.find(from), from.size(), to);
    std::ofstream out(path);
    out << t;
  };
  rewrite("numberofangles: 16", "numberofangles: 32");
  CHECK_THROWS_WITH(PrimitiveSet::load(path), Contains("another heading count or resolution"));
  rewrite("numberofangles: 16", "numberofangles: 8");
  CHECK_THROWS_WITH(PrimitiveSet::load(path), Contains("is not one of the file's 8"));
  rewrite("resolution_m: 0.10000000000000001", "resolution_m: 0.05");
  CHECK_THROWS_WITH(PrimitiveSet::load(path), Contains("another heading count or resolution"));
  rewrite("intermediateposes:", "intermediate_poses:");
  CHECK_THROWS_WITH(PrimitiveSet::load(path), Contains("expected 'intermediateposes:'"));
  CHECK_THROWS_WITH(PrimitiveSet::load(temp_file("missing.mprim")), Contains("cannot open"));

  // A map of another resolution.
  CHECK_THROWS_WITH(PrimitiveLattice(OccupancyGrid(10, 10, 0.05), set, car_footprint()),
                    Contains("the primitives are for resolution 0.1 m, the map's is 0.05 m"));
  std::filesystem::remove(path);

  PrimitiveOptions bad;
  bad.headings = 18;
  CHECK_THROWS_WITH(PrimitiveSet::generate(bad), Contains("headings must be a multiple of 4"));
  bad.headings = 16;
  bad.turning_radius = -1.0;
  CHECK_THROWS_WITH(PrimitiveSet::generate(bad), Contains("turning_radius must be positive"));
  bad.turning_radius = 1.0;
  bad.resolution = 0.0;
  CHECK_THROWS_WITH(PrimitiveSet::generate(bad), Contains("resolution must be positive"));
  bad.resolution = 0.1;
  bad.reverse_cost = 0.5;
  CHECK_THROWS_WITH(PrimitiveSet::generate(bad), Contains("reverse_cost must be >= 1"));
}

TEST_CASE("lattice A* returns Dijkstra's cost with fewer expansions, and its poses are collision-free",
          "[primitive_lattice]") {
  // A field of random boxes, replanned with and without the heuristics.
  for (const bool reverse : {false, true}) {
    World2D world;
    std::mt19937 rng(22);
    std::uniform_real_distribution<double> u(1.4, 4.6);
    for (int n = 0; n < 8; ++n) world.add_box(Eigen::Vector2d(u(rng), u(rng)), Eigen::Vector2d(0.5, 0.3), u(rng));
    const OccupancyGrid grid = OccupancyGrid::from_world(world, Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(6.0, 6.0), 0.1);
    PrimitiveLattice lattice(grid, small_set(reverse), car_footprint());
    World2D cells;
    add_cells(grid, cells);
    const Eigen::Vector3d start(0.45, 0.45, 0.0), goal(5.05, 4.95, std::numbers::pi / 2);
    LatticeQueryOptions dijkstra;
    dijkstra.curve_heuristic = false;
    dijkstra.grid_heuristic = false;
    dijkstra.analytic_expansion = false;
    LatticeQueryOptions plain;
    plain.analytic_expansion = false;
    const auto exact = lattice.plan(start, goal, dijkstra);
    const auto astar = lattice.plan(start, goal, plain);
    INFO("reverse " << reverse << ": " << exact.message << " / " << astar.message);
    REQUIRE(lattice.state_free(lattice.lattice_state(start)));
    REQUIRE(lattice.state_free(lattice.lattice_state(goal)));
    REQUIRE(exact.solved);
    REQUIRE(astar.solved);
    CHECK(astar.cost == Approx(exact.cost).epsilon(1e-9));
    CHECK(astar.expansions < exact.expansions / 3);
    // Weighted A* stays within its weight.
    LatticeQueryOptions weighted = plain;
    weighted.weight = 2.0;
    const auto greedy = lattice.plan(start, goal, weighted);
    REQUIRE(greedy.solved);
    CHECK(greedy.cost <= 2.0 * exact.cost + 1e-9);
    CHECK(greedy.cost >= exact.cost - 1e-9);
    // Every pose of the path, placed, meets no occupied cell (World2D on the cells as boxes) and no
    // obstacle of the world; the path joins the lattice states of start and goal.
    for (const auto& pose : astar.poses) CHECK_FALSE(cells.collides(car_footprint(), pose));
    for (const auto& pose : astar.poses) CHECK_FALSE(world.collides(car_footprint(), pose));
    CHECK((astar.poses.front() - lattice.pose_of(lattice.lattice_state(start))).norm() < 1e-12);
    CHECK((astar.poses.back().head<2>() - lattice.pose_of(lattice.lattice_state(goal)).head<2>()).norm() < 1e-9);
    // The curves chain: each starts where the previous ends.
    REQUIRE(astar.curves.size() == astar.primitives.size());
    for (std::size_t n = 1; n < astar.curves.size(); ++n)
      CHECK((astar.curves[n].start().head<2>() - astar.curves[n - 1].endpoint().head<2>()).norm() < 1e-9);
    // No lattice path beats the shortest curve between the two lattice states.
    const auto s = lattice.pose_of(lattice.lattice_state(start)), g = lattice.pose_of(lattice.lattice_state(goal));
    const double bound = reverse ? kinoplan::curves::reeds_shepp_distance(s, g, 0.5)
                                 : kinoplan::curves::dubins_distance(s, g, 0.5);
    CHECK(exact.length >= bound - 1e-9);

    // ARA*: every plan within its weight of the optimum, costs falling, and the optimum at the end.
    LatticeQueryOptions anytime;
    anytime.anytime = true;
    anytime.weight = 3.0;
    anytime.weight_step = 0.5;
    const auto ara = lattice.plan(start, goal, anytime);
    REQUIRE(ara.solved);
    REQUIRE(ara.improvements.size() >= 2);
    CHECK(ara.improvements.back().weight == 1.0);
    for (std::size_t n = 0; n < ara.improvements.size(); ++n) {
      CHECK(ara.improvements[n].cost <= ara.improvements[n].weight * exact.cost + 1e-9);
      if (n > 0) CHECK(ara.improvements[n].cost <= ara.improvements[n - 1].cost + 1e-12);
    }
    CHECK(ara.cost == Approx(exact.cost).epsilon(1e-9));

    // Analytic expansion: fewer expansions, a valid path that ends exactly at the goal's lattice
    // pose, never shorter than the shortest curve.
    const auto shot = lattice.plan(start, goal);
    REQUIRE(shot.solved);
    CHECK(shot.expansions <= astar.expansions);
    for (const auto& pose : shot.poses) CHECK_FALSE(cells.collides(car_footprint(), pose));
    CHECK((shot.poses.back().head<2>() - g.head<2>()).norm() < 1e-9);
    CHECK(std::abs(std::remainder(shot.poses.back().z() - g.z(), 2.0 * std::numbers::pi)) < 1e-9);
    CHECK(shot.length >= bound - 1e-9);
    for (std::size_t n = 1; n < shot.curves.size(); ++n)
      CHECK((shot.curves[n].start().head<2>() - shot.curves[n - 1].endpoint().head<2>()).norm() < 1e-9);
  }
}

TEST_CASE("the lattice heuristics are lower bounds on the cost to go (Dijkstra from every state)",
          "[primitive_lattice]") {
  // Cost to go from a few states, each by a plan without heuristics, against both heuristics.
  World2D world;
  world.add_box(Eigen::Vector2d(2.0, 2.0), Eigen::Vector2d(0.4, 2.6), 0.0);
  const OccupancyGrid grid = OccupancyGrid::from_world(world, Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(4.0, 4.0), 0.1);
  PrimitiveLattice lattice(grid, small_set(true), car_footprint());
  const Eigen::Vector3d goal(3.05, 2.05, std::numbers::pi / 2);
  LatticeQueryOptions none;
  none.curve_heuristic = false;
  none.grid_heuristic = false;
  none.analytic_expansion = false;
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(0.3, 3.7), ut(-3.1, 3.1);
  int checked = 0;
  for (int n = 0; n < 400 && checked < 12; ++n) {
    const Eigen::Vector3d start(u(rng), u(rng), ut(rng));
    const auto s = lattice.lattice_state(start);
    if (!lattice.state_free(s)) continue;
    const auto path = lattice.plan(start, goal, none);
    if (!path.solved) continue;
    const auto g = lattice.lattice_state(goal);
    // Query with both heuristics so the grid search is set up for this goal.
    lattice.plan(start, goal);
    CHECK(lattice.curve_heuristic(s, g) <= path.cost + 1e-9);
    CHECK(lattice.grid_heuristic(s.x(), s.y()) <= path.cost + 1e-9);
    ++checked;
  }
  CHECK(checked >= 8);
}

TEST_CASE("PrimitiveLattice rejects bad queries", "[primitive_lattice][errors]") {
  PrimitiveLattice lattice(OccupancyGrid(20, 20, 0.1), small_set(false), car_footprint());
  const Eigen::Vector3d inside(1.0, 1.0, 0.0);
  CHECK_THROWS_WITH(lattice.plan(Eigen::Vector3d(5.0, 1.0, 0.0), inside), Contains("start is not on the map"));
  CHECK_THROWS_WITH(lattice.plan(inside, Eigen::Vector3d(1.0, std::nan(""), 0.0)), Contains("goal must be finite"));
  LatticeQueryOptions o;
  o.weight = 0.5;
  CHECK_THROWS_WITH(lattice.plan(inside, inside, o), Contains("weight must be >= 1"));
  // A start whose footprint leaves the map is a failure, not an exception.
  const auto out = lattice.plan(Eigen::Vector3d(0.05, 1.0, 0.0), inside);
  CHECK_FALSE(out.solved);
  CHECK_THAT(out.message, Contains("start's lattice state is in collision"));
}
