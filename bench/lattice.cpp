// `kinoplan-bench lattice`: the (x, y, theta) motion-primitive lattice (planners/primitive_lattice.hpp)
// on a 512 x 512 occupancy map of a warehouse (0.05 m cells: shelves, cross aisles, clutter and a
// row of parking bays), 72 headings, a 0.9 x 0.6 m car-like robot of turning radius 0.8 m that may
// reverse (Reeds-Shepp primitives). Two query sets, parking (into a bay, heading fixed) and
// corridor (across the warehouse), each answered by
//   - ours, twice: weighted A* (weight 2) with analytic expansion, the navigation setting; and A*
//     proper (the lattice's optimum), both with the Reeds-Shepp table and the obstacle-aware grid
//     heuristic;
//   - OMPL: geometric RRTConnect on ReedsSheppStateSpace with the same turning radius, the same
//     validity test (our exact footprint test on the same grid, through a StateValidityChecker)
//     and OMPL's DiscreteMotionValidator at a resolution of half a cell, to its first solution;
//     the usual choice for a car on a map when no lattice planner is at hand.
// Rows: queries per second, the inverse of the median time per query (the lattice set-up, its
// primitives and heuristic table, is built once before timing, as a navigation stack would; a
// query's table entries are warmed by one untimed run), A*'s nodes expanded per second, and the median path
// length of each side (the lattice is optimal on the lattice; RRTConnect's first path is not;
// a ratio below 1 is a shorter path).

#include <ompl/base/ScopedState.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/StateValidityChecker.h>
#include <ompl/base/spaces/ReedsSheppStateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <cmath>
#include <iostream>
#include <numbers>
#include <optional>
#include <random>
#include <vector>

#include <kinoplan/collision/occupancy.hpp>
#include <kinoplan/collision/world.hpp>
#include <kinoplan/planners/primitive_lattice.hpp>
#include <kinoplan/planners/primitives.hpp>

#include "report.hpp"

namespace kinoplan::bench {
namespace {

namespace ob = ompl::base;
namespace og = ompl::geometric;
using collision::Footprint;
using collision::OccupancyGrid;
using collision::World2D;
using Pose = Eigen::Vector3d;

constexpr double kResolution = 0.05;
constexpr int kCells = 512;
constexpr double kExtent = kResolution * kCells;  // 25.6 m
constexpr double kTurningRadius = 0.8;

Footprint robot() { return Footprint::polygon({{-0.2, -0.3}, {0.7, -0.3}, {0.7, 0.3}, {-0.2, 0.3}}); }

// Shelves in rows with cross aisles, seeded clutter, and parking bays along the right wall.
World2D warehouse() {
  World2D world;
  for (int row = 0; row < 5; ++row) {
    const double y = 3.5 + 4.0 * row;
    world.add_box(Eigen::Vector2d(5.75, y), Eigen::Vector2d(5.5, 0.8));   // x in [3, 8.5]
    world.add_box(Eigen::Vector2d(14.0, y), Eigen::Vector2d(7.0, 0.8));   // x in [10.5, 17.5]
  }
  // Parking bays: 1.1 m wide, 1.6 m deep, between thin walls on x in [23.4, 25.6].
  for (int bay = 0; bay <= 14; ++bay) world.add_box(Eigen::Vector2d(24.5, 2.0 + 1.2 * bay), Eigen::Vector2d(2.2, 0.1));
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ux(1.0, 21.0), uy(1.0, 24.0), ua(0.0, std::numbers::pi);
  for (int n = 0; n < 40; ++n) {
    const Eigen::Vector2d c(ux(rng), uy(rng));
    bool on_shelf = false;
    for (int row = 0; row < 5; ++row) on_shelf = on_shelf || std::abs(c.y() - (3.5 + 4.0 * row)) < 1.2;
    if (!on_shelf) world.add_box(c, Eigen::Vector2d(0.35, 0.35), ua(rng));
  }
  return world;
}

struct Query {
  Pose start, goal;
};

// Parking: from the aisles into a bay, backing in (heading pi: facing out of the bay, toward -x)
// or driving in (heading 0). Corridor: between the far ends of the aisles.
std::vector<Query> queries(const planners::PrimitiveLattice& lattice, bool parking) {
  std::vector<Query> out;
  std::mt19937 rng(parking ? 11 : 12);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  while (out.size() < 10) {
    Query q;
    if (parking) {
      const int bay = static_cast<int>(u(rng) * 14.0);
      const int aisle = static_cast<int>(u(rng) * 6.0);
      q.start = Pose(19.0 + 2.0 * u(rng), 1.5 + 4.0 * aisle, u(rng) < 0.5 ? 0.0 : std::numbers::pi / 2);
      q.goal = Pose(24.45, 2.6 + 1.2 * bay, u(rng) < 0.5 ? std::numbers::pi : 0.0);
    } else {
      const int a = static_cast<int>(u(rng) * 6.0), b = static_cast<int>(u(rng) * 6.0);
      q.start = Pose(1.5 + u(rng), 1.5 + 4.0 * a, std::numbers::pi / 2 * std::floor(u(rng) * 4.0));
      q.goal = Pose(19.5 + u(rng), 1.5 + 4.0 * b, std::numbers::pi / 2 * std::floor(u(rng) * 4.0));
    }
    // Both sides get the lattice poses, so that they solve the same problem exactly.
    q.start = lattice.pose_of(lattice.lattice_state(q.start));
    q.goal = lattice.pose_of(lattice.lattice_state(q.goal));
    if (lattice.state_free(lattice.lattice_state(q.start)) && lattice.state_free(lattice.lattice_state(q.goal)))
      out.push_back(q);
  }
  return out;
}

class GridValidity : public ob::StateValidityChecker {
public:
  GridValidity(const ob::SpaceInformationPtr& si, const OccupancyGrid& grid, std::vector<collision::ConvexPiece> pieces)
      : ob::StateValidityChecker(si), grid_(grid), pieces_(std::move(pieces)) {}
  bool isValid(const ob::State* state) const override {
    const auto* s = state->as<ob::SE2StateSpace::StateType>();
    return grid_.footprint_free(pieces_, Pose(s->getX(), s->getY(), s->getYaw()));
  }

private:
  const OccupancyGrid& grid_;
  std::vector<collision::ConvexPiece> pieces_;
};

struct OmplAnswer {
  bool solved = false;
  double seconds = 0.0, length = 0.0;
};

OmplAnswer ompl_rrt_connect(const OccupancyGrid& grid, const Query& q, double time_limit) {
  auto space = std::make_shared<ob::ReedsSheppStateSpace>(kTurningRadius);
  ob::RealVectorBounds bounds(2);
  bounds.setLow(0.0);
  bounds.setHigh(kExtent);
  space->setBounds(bounds);
  og::SimpleSetup setup(space);
  setup.setStateValidityChecker(std::make_shared<GridValidity>(
      setup.getSpaceInformation(), grid, collision::convex_pieces(robot().shape())));
  // Half a cell between checked states along a Reeds-Shepp motion.
  setup.getSpaceInformation()->setStateValidityCheckingResolution(0.5 * kResolution / space->getMaximumExtent());
  ob::ScopedState<> start(space), goal(space);
  for (int i = 0; i < 3; ++i) {
    start[static_cast<unsigned>(i)] = q.start(i);
    goal[static_cast<unsigned>(i)] = q.goal(i);
  }
  // OMPL's SO2 holds [-pi, pi): our heading pi is its -pi.
  if (start[2] >= std::numbers::pi) start[2] -= 2.0 * std::numbers::pi;
  if (goal[2] >= std::numbers::pi) goal[2] -= 2.0 * std::numbers::pi;
  setup.setStartAndGoalStates(start, goal, 1e-6);
  setup.setPlanner(std::make_shared<og::RRTConnect>(setup.getSpaceInformation()));
  setup.setup();
  OmplAnswer out;
  ob::PlannerStatus status;
  out.seconds = time_once([&] { status = setup.solve(time_limit); });
  out.solved = status == ob::PlannerStatus::EXACT_SOLUTION;
  if (out.solved) out.length = setup.getSolutionPath().length();
  return out;
}

}  // namespace

std::vector<Comparison> run_lattice_suite(const Options& options) {
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  ompl::RNG::setSeed(1);
  const World2D world = warehouse();
  const OccupancyGrid grid =
      OccupancyGrid::from_world(world, Eigen::Vector2d::Zero(), Eigen::Vector2d(kExtent, kExtent), kResolution);
  planners::PrimitiveOptions po;
  po.headings = 72;
  po.resolution = kResolution;
  po.turning_radius = kTurningRadius;
  po.reverse = true;
  double setup_seconds = 0.0;
  std::optional<planners::PrimitiveLattice> lattice;
  setup_seconds = time_once([&] { lattice.emplace(grid, planners::PrimitiveSet::generate(po), robot()); });
  if (options.progress)
    std::cerr << "lattice: 512 x 512 map, 72 headings, " << lattice->primitives().size() << " primitives, set up in "
              << setup_seconds << " s\n";
  std::vector<Comparison> rows;
  const int repeats = std::max(1, options.repeats / 2);
  // Weighted A* with analytic expansion, the navigation setting (Smac's is alike); A* proper
  // (weight 1, no analytic expansion) for the lattice's optimum, timed once per query.
  planners::LatticeQueryOptions fast;
  fast.weight = 2.0;
  planners::LatticeQueryOptions optimal;
  optimal.analytic_expansion = false;
  for (const bool parking : {true, false}) {
    const std::string name = parking ? "parking (10 queries)" : "corridor (10 queries)";
    const std::vector<Query> set = queries(*lattice, parking);
    std::vector<double> ours, theirs, optimal_times, our_length, optimal_length, their_length, rates;
    int our_solved = 0, optimal_solved = 0, their_solved = 0;
    for (std::size_t n = 0; n < set.size(); ++n) {
      const Query& q = set[n];
      // Warm the heuristic table for this goal class once, untimed (a long-running planner has it).
      lattice->plan(q.start, q.goal, fast);
      std::vector<double> times;
      planners::LatticePath path;
      for (int r = 0; r < repeats; ++r) times.push_back(time_once([&] { path = lattice->plan(q.start, q.goal, fast); }));
      ours.push_back(median(times));
      if (path.solved) {
        ++our_solved;
        our_length.push_back(path.length);
      }
      planners::LatticePath best;
      optimal_times.push_back(time_once([&] { best = lattice->plan(q.start, q.goal, optimal); }));
      if (best.solved) {
        ++optimal_solved;
        optimal_length.push_back(best.length);
        rates.push_back(static_cast<double>(best.expansions) / std::max(best.seconds, 1e-9));
      }
      std::vector<double> ompl_times, ompl_lengths;
      for (int r = 0; r < repeats; ++r) {
        const OmplAnswer a = ompl_rrt_connect(grid, q, 10.0 * options.scale);
        ompl_times.push_back(a.seconds);
        if (a.solved) ompl_lengths.push_back(a.length);
      }
      theirs.push_back(median(ompl_times));
      if (!ompl_lengths.empty()) {
        ++their_solved;
        their_length.push_back(median(ompl_lengths));
      }
      if (options.progress)
        std::cerr << "  " << name << " " << n + 1 << "/" << set.size() << ": weighted A* " << ours.back() * 1e3
                  << " ms (" << path.expansions << " expansions, " << path.length << " m), A* "
                  << optimal_times.back() * 1e3 << " ms (" << best.expansions << " expansions, " << best.length
                  << " m), RRTConnect " << theirs.back() * 1e3 << " ms"
                  << (ompl_lengths.empty() ? " (unsolved)" : "") << "\n";
    }
    const auto row = [&](const std::string& problem, const std::string& metric, double a, double b, bool baseline) {
      Comparison c;
      c.suite = "lattice";
      c.problem = problem;
      c.metric = metric;
      if (baseline) c.baseline = "OMPL geometric RRTConnect, ReedsSheppStateSpace";
      c.ours = a;
      c.theirs = b;
      c.repeats = repeats;
      rows.push_back(c);
    };
    const auto solved = [](int a, int b) { return " " + std::to_string(a) + "/" + std::to_string(b); };
    const auto med = [](const std::vector<double>& v) { return v.empty() ? 0.0 : median(v); };
    // Queries per second: the inverse of the median time per query, so the ratio is the speed-up.
    row(name + " wA*" + solved(our_solved, their_solved), "queries/s", 1.0 / median(ours), 1.0 / median(theirs), true);
    row(name + " wA*", "path length m", med(our_length), med(their_length), true);
    row(name + " A*" + solved(optimal_solved, their_solved), "queries/s", 1.0 / median(optimal_times),
        1.0 / median(theirs), true);
    row(name + " A*", "path length m", med(optimal_length), med(their_length), true);
    row(name + " A*", "expansions/s", med(rates), 0.0, false);
  }
  return rows;
}

}  // namespace kinoplan::bench
