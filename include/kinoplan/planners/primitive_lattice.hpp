#pragma once
/// \file primitive_lattice.hpp
/// Search on a motion-primitive lattice over an occupancy grid (Section 14.2.3 and Section 2.2;
/// SBPL's and Nav2 Smac's state lattice planners do the same job): the lattice states (cell,
/// heading) of primitives.hpp, an edge per primitive whose footprint sweep meets no occupied cell,
/// and A* from the start's lattice state to the goal's.
///
/// Heuristic: h = max(h_curve, h_grid), both lower bounds on the cost to go.
/// - h_curve: the shortest Dubins path (forward-only sets) or Reeds-Shepp path (sets with reverse)
///   of the set's turning radius between the state and the goal, which no sequence of primitives
///   beats (every primitive is a curve of curvature at most 1 / rho, and costs at least its
///   length). It depends only on the state relative to the goal, so it is tabulated once per
///   lattice (filled on first use, kept across queries) in a window of +-`table_cells` cells
///   around the goal, per goal heading modulo a quarter turn (the lattice is invariant under
///   quarter turns); outside the window it is the straight-line distance.
/// - h_grid: the obstacle-aware distance on a coarse grid (cells of f x f map cells), from a
///   Dijkstra search grown from the goal's coarse cell on demand (resumed until the cell asked for
///   is settled; 8-connected, corners may be cut). A map cell is blocked for the reference point
///   when its clearance is below the radius of the largest disc about the reference point that the
///   footprint contains, less the cell's half-diagonal and half side (the reference point of a
///   valid pose is at least that far from every occupied cell's centre); a coarse cell is blocked
///   when all its map cells are. Grid distance over-estimates the length of the path it follows by
///   at most sqrt(4 - 2 sqrt 2) = 1.0824 (octile against straight) plus a coarse cell at each end,
///   so h_grid = max(0, D / 1.0824 - 2 f r) keeps it a lower bound.
///
/// Edges: a primitive's check poses are spaced so that no point of the footprint moves more than
/// r / 2 between them (r / 2 of arc length over 1 + R / rho, R the footprint's bounding radius
/// about the reference point). Since lattice states sit at cell centres, the cells the footprint
/// meets at those poses (OccupancyGrid::footprint_free's test) are the same, relative to the start
/// cell, from every cell: each primitive's swath is computed once, as merged intervals per row, and
/// an edge costs one prefix-count lookup per row of its swath, or none when the start cell's
/// clearance exceeds the distance to the swath's farthest cell.
///
/// With weight w > 1 the search is weighted A* (f = g + w h), whose cost is within w of the
/// lattice's optimum; `anytime` runs ARA* (Likhachev, Gordon and Thrun 2003), lowering w after each
/// plan and reusing the search. Deterministic.

#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <numbers>
#include <optional>
#include <queue>
#include <string>
#include <utility>
#include <vector>

#include "kinoplan/collision/occupancy.hpp"
#include "kinoplan/collision/world.hpp"
#include "kinoplan/core/errors.hpp"
#include "kinoplan/curves/dubins.hpp"
#include "kinoplan/curves/path.hpp"
#include "kinoplan/curves/reeds_shepp.hpp"
#include "kinoplan/planners/flat_index_map.hpp"
#include "kinoplan/planners/primitives.hpp"

namespace kinoplan::planners {

/// Options of one lattice query.
struct LatticeQueryOptions {
  double weight = 1.0;                         ///< w >= 1 (A* at 1)
  double time_limit = 10.0;                    ///< seconds
  std::uint64_t max_expansions = 100'000'000;  ///< A* pops
  bool curve_heuristic = true;                 ///< use h_curve
  bool grid_heuristic = true;                  ///< use h_grid
  /// Analytic expansion (Dolgov et al.'s Hybrid A*, Nav2 Smac): now and then the shortest
  /// Dubins / Reeds-Shepp curve from the expanded state to the goal is tried and, if its footprint
  /// sweep is free, ends the search. Much faster in open space, but the plan is then no longer the
  /// lattice's optimum (its cost is still exact). Off: A* proper.
  bool analytic_expansion = true;
  /// With analytic expansion, the curve is tried every max(1, floor(h_curve / (ratio rho)))
  /// expansions: every expansion near the goal, rarely far from it.
  double analytic_ratio = 1.0;
  /// ARA*: a first plan with `weight`, then weight lowered by weight_step and the plan improved,
  /// reusing the search, down to 1 (the lattice's optimum) or the time limit. Analytic expansion
  /// is off in this mode (it would void the weight's bound).
  bool anytime = false;
  double weight_step = 0.5;  ///< ARA*'s decrement of the weight, > 0
  /// The goal is the goal's cell with any heading within this angle (rad, >= 0; may be +infinity)
  /// of the goal's, and always the nearest heading: a goal region rather than one lattice state.
  /// h_curve is then the least over those headings (not used beyond 8 headings: h_grid alone),
  /// and an analytic expansion aims at the heading of least curve length.
  double goal_heading_tolerance = 0.0;
};

/// One plan found by a lattice query (ARA* finds a sequence of them).
struct LatticeImprovement {
  double seconds;  ///< since the query started
  double cost;     ///< the best cost so far
  double weight;   ///< the weight of the search that found it (its cost is within weight of optimal)
};

/// The answer of a lattice query.
struct LatticePath {
  bool solved = false;
  std::string message;
  double cost = 0.0;    ///< sum of the primitives' costs
  double length = 0.0;  ///< sum of their lengths (m)
  /// The lattice states (cell i, cell j, heading k), start first.
  std::vector<Eigen::Vector3i> states;
  /// The primitive taken out of each state but the last: its index in primitives().from(k).
  std::vector<int> primitives;
  /// The path's poses in the map's frame (the primitives' poses, placed).
  std::vector<Eigen::Vector3d> poses;
  /// The primitives' curves in the map's frame, when the set has curves, then the analytic
  /// expansion's curve to the goal if it ended the search.
  std::vector<curves::CurvePath> curves;
  bool analytic = false;  ///< the last curve is an analytic expansion (not a primitive)
  /// The plans found, in order (one without `anytime`).
  std::vector<LatticeImprovement> improvements;
  std::uint64_t expansions = 0;  ///< states popped and expanded
  std::uint64_t generated = 0;   ///< successor states created
  double seconds = 0.0;          ///< the query's wall time
};

/// A motion-primitive lattice over an occupancy grid for a rigid footprint (see the file
/// comment). Queries share the curve heuristic's table.
class PrimitiveLattice {
public:
  static constexpr const char* where = "PrimitiveLattice";

  /// Throws kinoplan::invalid_argument when the primitives' resolution is not the map's.
  /// `table_cells`: the half-width of h_curve's table; `grid_factor`: h_grid's grid has cells of
  /// grid_factor x grid_factor map cells (0: about a quarter of the turning radius, at least 1).
  PrimitiveLattice(collision::OccupancyGrid map, PrimitiveSet primitives, const collision::Footprint& footprint,
                   int table_cells = 48, int grid_factor = 0)
      : map_(std::move(map)), primitives_(std::move(primitives)), pieces_(collision::convex_pieces(footprint.shape())),
        table_cells_(table_cells) {
    if (grid_factor < 0 || grid_factor > 64)
      check::fail(where, "grid_factor must lie in [0, 64], got " + std::to_string(grid_factor));
    factor_ = grid_factor > 0 ? grid_factor
                              : std::clamp(static_cast<int>(std::floor(0.25 * primitives_.turning_radius() /
                                                                       map_.resolution())),
                                           1, 8);
    if (std::abs(primitives_.resolution() - map_.resolution()) > 1e-9 * map_.resolution())
      check::fail(where, "the primitives are for resolution " + check::format_number(primitives_.resolution()) +
                             " m, the map's is " + check::format_number(map_.resolution()) + " m");
    if (table_cells < 0 || table_cells > 512)
      check::fail(where, "table_cells must lie in [0, 512], got " + std::to_string(table_cells));
    K_ = primitives_.headings();
    bounding_radius_ = footprint.bounding_radius();
    reference_disc_ = reference_disc_radius();
    for (int k = 0, n = 0; k < K_; n += static_cast<int>(primitives_.from(k).size()), ++k) first_primitive_.push_back(n);
    build_swaths();
    build_coarse_grid();
    if (K_ % 4 == 0) tables_.resize(static_cast<std::size_t>(K_ / 4));
  }

  const collision::OccupancyGrid& map() const { return map_; }
  const PrimitiveSet& primitives() const { return primitives_; }

  /// The lattice state nearest a pose: its cell and nearest heading.
  Eigen::Vector3i lattice_state(const Eigen::Vector3d& pose) const {
    const Eigen::Vector2i c = map_.cell_of(pose.head<2>());
    return {c.x(), c.y(), primitives_.nearest_heading(pose.z())};
  }
  /// The pose of a lattice state: its cell's centre and heading.
  Eigen::Vector3d pose_of(const Eigen::Vector3i& s) const {
    const Eigen::Vector2d c = map_.cell_center(s.x(), s.y());
    return {c.x(), c.y(), primitives_.heading_angle(s.z())};
  }
  /// Whether the footprint at lattice state s meets no occupied cell.
  bool state_free(const Eigen::Vector3i& s) const { return pose_free(pose_of(s)); }

  /// The least-cost path (with weight 1) on the lattice from the lattice state of `start` to
  /// that of `goal` (both rounded to the lattice: their cells and nearest headings). Throws
  /// kinoplan::invalid_argument for poses that are not finite or not on the map, a weight below 1
  /// or a time limit that is not positive; a start or goal in collision is a failure with a
  /// message, not an exception.
  LatticePath plan(const Eigen::Vector3d& start, const Eigen::Vector3d& goal, const LatticeQueryOptions& options = {}) {
    const auto t0 = std::chrono::steady_clock::now();
    check::finite(start, where, "start");
    check::finite(goal, where, "goal");
    if (!std::isfinite(options.analytic_ratio) || !(options.analytic_ratio > 0.0))
      check::fail(where, "analytic_ratio must be positive and finite, got " + check::format_number(options.analytic_ratio));
    if (!std::isfinite(options.weight) || !(options.weight >= 1.0))
      check::fail(where, "weight must be >= 1 and finite, got " + check::format_number(options.weight));
    check::positive(options.time_limit, where, "time_limit");
    check::positive(options.weight_step, where, "weight_step");
    if (std::isnan(options.goal_heading_tolerance) || !(options.goal_heading_tolerance >= 0.0))
      check::fail(where, "goal_heading_tolerance must be >= 0, got " + check::format_number(options.goal_heading_tolerance));
    const Eigen::Vector3i s0 = lattice_state(start), sg = lattice_state(goal);
    for (const auto& [name, s] : {std::pair{"start", s0}, std::pair{"goal", sg}})
      if (!map_.inside(s.x(), s.y())) check::fail(where, std::string(name) + " is not on the map");
    LatticePath out;
    const auto finish = [&](std::string message) {
      out.message = std::move(message);
      out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      return out;
    };
    if (!state_free(s0)) return finish("the start's lattice state is in collision");
    goal_ = sg;
    goal_headings_.clear();
    goal_heading_mask_.assign(static_cast<std::size_t>(K_), false);
    for (int k = 0; k < K_; ++k) {
      const double off = std::abs(std::remainder(primitives_.heading_angle(k) - goal.z(), 2.0 * std::numbers::pi));
      const Eigen::Vector3i g(sg.x(), sg.y(), k);
      if ((k == sg.z() || off <= options.goal_heading_tolerance) && state_free(g)) {
        goal_headings_.push_back(k);
        goal_heading_mask_[static_cast<std::size_t>(k)] = true;
      }
    }
    if (goal_headings_.empty()) return finish("the goal's lattice state is in collision");
    weight_ = options.weight;
    use_curve_ = options.curve_heuristic;
    use_grid_ = options.grid_heuristic;
    if (use_grid_) start_grid_search();

    nodes_.clear();
    index_.clear();
    incons_.clear();
    open_ = {};
    nodes_.push_back({s0, 0.0, heuristic(s0), -1, -1, true, 0, false});
    index_.insert(key(s0), 0);
    goal_id_ = is_goal(s0) ? 0 : -1;
    deadline_ = t0 + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                         std::chrono::duration<double>(std::min(options.time_limit, 1.0e9)));
    // ARA* (Likhachev, Gordon and Thrun 2003): ImprovePath with weight w, publish, lower w by
    // weight_step, move INCONS into OPEN, re-key OPEN, empty CLOSED, repeat down to 1. Without
    // `anytime`, a single ImprovePath with the weight, reopening closed states (A* proper at 1).
    const bool anytime = options.anytime;
    double weight = options.weight;
    LatticePath best;
    best.message = "lattice exhausted: no path";
    for (iteration_ = 1;; ++iteration_) {
      weight_ = weight;
      rekey_open();
      const std::string why = improve_path(options, anytime, out);
      if (why == "goal reached" || why == "goal reached by analytic expansion") {
        LatticePath found;
        if (why == "goal reached") {
          extract(goal_id_, found);
        } else {
          found = std::move(analytic_path_);
        }
        if (!best.solved || found.cost < best.cost - 1e-12) {
          found.message = why;
          found.solved = true;
          best = std::move(found);
        }
        out.improvements.push_back(
            {std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), best.cost, weight});
      } else {
        if (!best.solved) best.message = why;
        else if (why != "lattice exhausted: no path") best.message = why + " (best plan of weight " +
                                                                   check::format_number(out.improvements.back().weight) + ")";
        break;
      }
      if (!anytime || weight <= 1.0) break;
      weight = std::max(1.0, weight - options.weight_step);
    }
    best.expansions = out.expansions;
    best.generated = out.generated;
    best.improvements = std::move(out.improvements);
    out = std::move(best);
    return finish(out.message);
  }

  /// h_curve of the file comment between lattice state s and the last query's goal (exposed for
  /// tests).
  double curve_heuristic(const Eigen::Vector3i& s, const Eigen::Vector3i& goal) {
    const int quarter = K_ / 4;
    if (K_ % 4 != 0 || table_cells_ == 0) return curve_distance(s, goal);
    // Rotate the state about the goal by -q quarter turns, q = goal heading / (K / 4).
    const int q = goal.z() / quarter;
    Eigen::Vector2i d = s.head<2>() - goal.head<2>();
    for (int turn = 0; turn < q; ++turn) d = Eigen::Vector2i(d.y(), -d.x());
    const int W = table_cells_;
    // Outside the window: the straight-line distance, a lower bound that costs nothing (a curve
    // computed per state there cost about 2 us, 30x an expansion's other work, measured on the
    // parallel-parking scenario at r = 0.15 m); far from the goal h_grid is the better bound.
    if (std::abs(d.x()) > W || std::abs(d.y()) > W)
      return map_.resolution() * std::hypot(static_cast<double>(d.x()), static_cast<double>(d.y()));
    const int g0 = goal.z() - q * quarter, k = PrimitiveSet::wrap_heading(s.z() - q * quarter, K_);
    std::vector<float>& table = tables_[static_cast<std::size_t>(g0)];
    const std::size_t side = static_cast<std::size_t>(2 * W + 1);
    if (table.empty()) table.assign(side * side * static_cast<std::size_t>(K_), -1.0f);
    float& entry = table[(static_cast<std::size_t>(d.y() + W) * side + static_cast<std::size_t>(d.x() + W)) *
                             static_cast<std::size_t>(K_) +
                         static_cast<std::size_t>(k)];
    if (entry < 0.0f) {
      // Rounded down to float: still a lower bound.
      const double exact = curve_distance(Eigen::Vector3i(d.x(), d.y(), k), Eigen::Vector3i(0, 0, g0));
      float f = static_cast<float>(exact);
      if (static_cast<double>(f) > exact) f = std::nextafter(f, 0.0f);
      entry = f;
    }
    return entry;
  }

  /// h_grid of the file comment for cell (i, j) towards the last query's goal (infinite when the
  /// grid search cannot reach it).
  double grid_heuristic(int i, int j) {
    if (!map_.inside(i, j)) return std::numeric_limits<double>::infinity();
    const std::size_t c = static_cast<std::size_t>(j / factor_) * static_cast<std::size_t>(coarse_width_) +
                          static_cast<std::size_t>(i / factor_);
    while (!grid_closed_[c] && !grid_open_.empty()) settle_next();
    if (!grid_closed_[c]) return std::numeric_limits<double>::infinity();
    return std::max(0.0, grid_distance_[c] / octile_excess - 2.0 * factor_ * map_.resolution());
  }
  /// The downsampling factor of h_grid's grid.
  int grid_heuristic_factor() const { return factor_; }

private:
  static constexpr double octile_excess = 1.0823922002923940;  // sqrt(4 - 2 sqrt 2)

  struct Node {
    Eigen::Vector3i state;
    double g;
    double h;
    int parent;
    int primitive;
    bool in_open;
    int closed_in;  // the ARA* iteration that last expanded it (0: none)
    bool incons;    // in INCONS
  };
  struct Entry {
    double f, g;
    int id;
  };
  struct Later {  // least f first, then larger g, then older
    bool operator()(const Entry& a, const Entry& b) const {
      if (a.f != b.f) return a.f > b.f;
      if (a.g != b.g) return a.g < b.g;
      return a.id > b.id;
    }
  };

  std::uint64_t key(const Eigen::Vector3i& s) const {
    return (static_cast<std::uint64_t>(s.y()) * static_cast<std::uint64_t>(map_.width()) +
            static_cast<std::uint64_t>(s.x())) *
               static_cast<std::uint64_t>(K_) +
           static_cast<std::uint64_t>(s.z());
  }

  bool is_goal(const Eigen::Vector3i& s) const {
    return s.x() == goal_.x() && s.y() == goal_.y() && goal_heading_mask_[static_cast<std::size_t>(s.z())];
  }

  // h_curve to the goal set: the least over its headings (a lower bound to each), none beyond 8.
  double goal_curve_heuristic(const Eigen::Vector3i& s) {
    if (goal_headings_.size() > 8) return 0.0;
    double h = std::numeric_limits<double>::infinity();
    for (const int k : goal_headings_) h = std::min(h, curve_heuristic(s, {goal_.x(), goal_.y(), k}));
    return h;
  }

  double heuristic(const Eigen::Vector3i& s) {
    double h = 0.0;
    if (use_curve_) h = goal_curve_heuristic(s);
    if (use_grid_) h = std::max(h, grid_heuristic(s.x(), s.y()));
    return h;
  }

  // The exact shortest curve between two lattice states' poses (cell offsets in cells).
  double curve_distance(const Eigen::Vector3i& s, const Eigen::Vector3i& goal) const {
    const double r = map_.resolution(), rho = primitives_.turning_radius();
    if (!(rho > 0.0)) return r * (s.head<2>() - goal.head<2>()).cast<double>().norm();  // no radius known
    const curves::Pose a(s.x() * r, s.y() * r, primitives_.heading_angle(s.z()));
    const curves::Pose b(goal.x() * r, goal.y() * r, primitives_.heading_angle(goal.z()));
    return primitives_.reverse() ? curves::reeds_shepp_distance(a, b, rho) : curves::dubins_distance(a, b, rho);
  }

  // One ImprovePath of ARA* at weight_: expands while the goal's g exceeds the least key in OPEN.
  // Returns "goal reached" (goal_id_ set), "goal reached by analytic expansion" (analytic_path_
  // set), "lattice exhausted: no path", or a limit's message.
  std::string improve_path(const LatticeQueryOptions& options, bool anytime, LatticePath& out) {
    while (!open_.empty()) {
      const Entry e = open_.top();
      Node& node = nodes_[static_cast<std::size_t>(e.id)];
      if (!node.in_open || e.g != node.g || e.f != node.g + weight_ * node.h) {  // stale
        open_.pop();
        continue;
      }
      if (goal_id_ >= 0 && nodes_[static_cast<std::size_t>(goal_id_)].g <= e.f) return "goal reached";
      open_.pop();
      node.in_open = false;
      node.closed_in = iteration_;
      const Eigen::Vector3i s = node.state;
      const double g = node.g;
      if (is_goal(s)) {
        if (goal_id_ < 0 || g < nodes_[static_cast<std::size_t>(goal_id_)].g) goal_id_ = e.id;
        return "goal reached";
      }
      if (++out.expansions > options.max_expansions) return "expansion limit reached";
      if ((out.expansions & 255) == 0 && std::chrono::steady_clock::now() > deadline_) return "time limit reached";
      if (!anytime && options.analytic_expansion && primitives_.turning_radius() > 0.0) {
        const double h = goal_headings_.size() > 8 ? grid_heuristic(s.x(), s.y()) : goal_curve_heuristic(s);
        const auto every = static_cast<std::uint64_t>(
            std::max(1.0, std::floor(h / (options.analytic_ratio * primitives_.turning_radius()))));
        if (out.expansions % every == 0) {
          if (auto shot = analytic_curve(s)) {
            const Eigen::Vector3i end(goal_.x(), goal_.y(), primitives_.nearest_heading(shot->endpoint().z()));
            analytic_path_ = LatticePath();
            extract(e.id, analytic_path_);
            analytic_path_.cost += curve_cost(*shot);
            analytic_path_.length += shot->length();
            const auto rows = shot->sample(0.5 * map_.resolution());
            for (Eigen::Index i = 1; i < rows.rows(); ++i) analytic_path_.poses.emplace_back(rows.row(i).transpose());
            analytic_path_.states.push_back(end);
            analytic_path_.curves.push_back(*shot);
            analytic_path_.analytic = true;
            return "goal reached by analytic expansion";
          }
        }
      }
      const auto& list = primitives_.from(s.z());
      for (std::size_t p = 0; p < list.size(); ++p) {
        const MotionPrimitive& prim = list[p];
        const Eigen::Vector3i t(s.x() + prim.offset.x(), s.y() + prim.offset.y(), prim.end_heading);
        if (!map_.inside(t.x(), t.y())) continue;
        const double gt = g + prim.cost;
        const std::uint64_t kt = key(t);
        int id = index_.find(kt);
        if (id >= 0 && nodes_[static_cast<std::size_t>(id)].g <= gt) continue;
        if (!primitive_free(s, s.z(), p)) continue;
        if (id < 0) {
          const double h = heuristic(t);
          if (!std::isfinite(h)) continue;  // cut off from the goal on the grid
          id = static_cast<int>(nodes_.size());
          nodes_.push_back({t, gt, h, e.id, static_cast<int>(p), false, 0, false});
          index_.insert(kt, id);
          ++out.generated;
        }
        Node& n = nodes_[static_cast<std::size_t>(id)];
        n.g = gt;
        if (is_goal(t) && (goal_id_ < 0 || gt < nodes_[static_cast<std::size_t>(goal_id_)].g)) goal_id_ = id;
        n.parent = e.id;
        n.primitive = static_cast<int>(p);
        if (anytime && n.closed_in == iteration_) {
          if (!n.incons) {
            n.incons = true;
            incons_.push_back(id);
          }
        } else {
          n.in_open = true;
          open_.push({gt + weight_ * n.h, gt, id});
        }
      }
    }
    return goal_id_ >= 0 && std::isfinite(nodes_[static_cast<std::size_t>(goal_id_)].g) ? "goal reached"
                                                                                       : "lattice exhausted: no path";
  }

  // OPEN re-keyed for weight_, with INCONS moved in (ARA*'s step between searches).
  void rekey_open() {
    std::vector<Entry> entries;
    for (const int id : incons_) {
      nodes_[static_cast<std::size_t>(id)].in_open = true;
      nodes_[static_cast<std::size_t>(id)].incons = false;
    }
    incons_.clear();
    for (std::size_t id = 0; id < nodes_.size(); ++id) {
      const Node& n = nodes_[id];
      if (n.in_open) entries.push_back({n.g + weight_ * n.h, n.g, static_cast<int>(id)});
    }
    open_ = std::priority_queue<Entry, std::vector<Entry>, Later>(Later{}, std::move(entries));
  }

  // The shortest curve from lattice state s to the goal, if its footprint sweep is free (poses
  // spaced as the swaths' check poses).
  std::optional<curves::CurvePath> analytic_curve(const Eigen::Vector3i& s) const {
    const double rho = primitives_.turning_radius();
    const curves::Pose a = pose_of(s);
    // The goal heading of the shortest curve.
    curves::Pose b = pose_of(goal_);
    double best = std::numeric_limits<double>::infinity();
    for (const int k : goal_headings_) {
      const curves::Pose c = pose_of({goal_.x(), goal_.y(), k});
      const double d = primitives_.reverse() ? curves::reeds_shepp_distance(a, c, rho) : curves::dubins_distance(a, c, rho);
      if (d < best) best = d, b = c;
    }
    curves::CurvePath path = primitives_.reverse() ? curves::reeds_shepp(a, b, rho) : curves::dubins(a, b, rho);
    const double spacing = 0.5 * map_.resolution() / (1.0 + bounding_radius_ / rho);
    const double total = path.length();
    const auto steps = static_cast<int>(std::ceil(total / spacing));
    // From the goal end, every 8th pose first: a shot mostly fails near the goal, where the
    // obstacles are (as GoalSteer's shots in goal_steer.hpp).
    for (int i = steps; i >= 1; i -= 8)
      if (!pose_free(path.at(std::min(total, i * spacing)))) return std::nullopt;
    for (int i = steps; i >= 1; --i)
      if ((steps - i) % 8 != 0 && !pose_free(path.at(std::min(total, i * spacing)))) return std::nullopt;
    return path;
  }

  // A curve's cost as a primitive's: its length, the backward segments times reverse_cost.
  double curve_cost(const curves::CurvePath& path) const {
    double cost = 0.0;
    for (int i = 0; i < path.size(); ++i)
      cost += path.segment_length(i) * (path.segment(i).gear < 0 ? primitives_.reverse_cost() : 1.0);
    return cost;
  }

  // The radius of the largest disc about the reference point inside the footprint (0 if the
  // reference point is not inside): the least distance to a piece's boundary, over the pieces
  // holding the origin.
  double reference_disc_radius() const {
    double best = 0.0;
    for (const collision::ConvexPiece& p : pieces_) {
      if (p.disc) {
        best = std::max(best, p.radius - p.center.norm());
        continue;
      }
      double inside = std::numeric_limits<double>::infinity();
      const std::size_t n = p.vertices.size();
      for (std::size_t k = 0; k < n; ++k) {
        const Eigen::Vector2d a = p.vertices[k], b = p.vertices[(k + 1) % n];
        const Eigen::Vector2d e = b - a;
        // Counter-clockwise: the interior is to the left of each edge.
        inside = std::min(inside, (e.x() * (-a.y()) - e.y() * (-a.x())) / e.norm());
      }
      best = std::max(best, inside);
    }
    return std::max(0.0, best);
  }

  // The swath of every primitive (see the file comment): the cells its footprint meets at its
  // check poses, relative to the start cell, as merged intervals per row.
  void build_swaths() {
    const double r = map_.resolution(), rho = primitives_.turning_radius();
    swath_offsets_.assign(static_cast<std::size_t>(K_), {});
    for (int k = 0; k < K_; ++k) {
      for (const MotionPrimitive& p : primitives_.from(k)) {
        swath_offsets_[static_cast<std::size_t>(k)].push_back(static_cast<int>(spans_.size()));
        std::vector<Eigen::Vector3d> poses;
        if (p.curve && rho > 0.0) {
          const auto rows = p.curve->sample(0.5 * r / (1.0 + bounding_radius_ / rho));
          for (Eigen::Index i = 1; i < rows.rows(); ++i) poses.emplace_back(rows.row(i).transpose());
        } else {
          poses.assign(p.poses.begin() + 1, p.poses.end());
        }
        // Row -> covered cells, in cell units with the start cell (0, 0) and its centre (0.5, 0.5).
        std::vector<std::pair<int, std::pair<int, int>>> raw;
        for (const Eigen::Vector3d& q : poses)
          for (const collision::ConvexPiece& piece : pieces_)
            collision::detail::for_each_row_span(
                piece, Eigen::Vector2d(q.x() + 0.5 * r, q.y() + 0.5 * r), std::cos(q.z()), std::sin(q.z()), 1.0 / r,
                [&](int j, double lo, double hi) {
                  raw.push_back({j, {static_cast<int>(std::floor(lo)), static_cast<int>(std::floor(hi))}});
                });
        std::sort(raw.begin(), raw.end());
        double radius = 0.0;
        for (std::size_t a = 0; a < raw.size();) {
          Span span{raw[a].first, raw[a].second.first, raw[a].second.second};
          std::size_t b = a + 1;
          while (b < raw.size() && raw[b].first == span.row && raw[b].second.first <= span.hi + 1) {
            span.hi = std::max(span.hi, raw[b].second.second);
            ++b;
          }
          spans_.push_back(span);
          for (const int i : {span.lo, span.hi})
            radius = std::max(radius, r * std::hypot(static_cast<double>(i), static_cast<double>(span.row)));
          a = b;
        }
        swath_radius_.push_back(radius);
      }
      swath_offsets_[static_cast<std::size_t>(k)].push_back(static_cast<int>(spans_.size()));
    }
  }

  bool pose_free(const Eigen::Vector3d& pose) const {
    const Eigen::Vector2i c = map_.cell_of(pose.head<2>());
    if (!map_.inside(c.x(), c.y())) return false;
    if (map_.clearance(c.x(), c.y()) >= bounding_radius_ + std::numbers::sqrt2 * map_.resolution()) return true;
    return map_.footprint_free(pieces_, pose);
  }

  // Primitive p of heading k from state s (whose own pose was checked when it was reached): no
  // occupied cell in its swath. A start cell farther than the swath's farthest cell centre from
  // every occupied centre needs no lookup.
  bool primitive_free(const Eigen::Vector3i& s, int k, std::size_t p) const {
    const auto& offsets = swath_offsets_[static_cast<std::size_t>(k)];
    const int id = offsets[p];
    if (map_.clearance(s.x(), s.y()) > swath_radius_[static_cast<std::size_t>(first_primitive_[static_cast<std::size_t>(k)]) + p])
      return true;
    for (int i = id; i < offsets[p + 1]; ++i) {
      const Span& span = spans_[static_cast<std::size_t>(i)];
      if (map_.occupied_in_row(s.y() + span.row, s.x() + span.lo, s.x() + span.hi) > 0) return false;
    }
    return true;
  }

  // The coarse cells of h_grid (f x f map cells each, f = the downsampling factor): blocked when
  // every map cell in it is blocked for the reference point (its clearance is below the
  // threshold of the file comment), so a coarse path exists wherever a fine one does.
  void build_coarse_grid() {
    const double r = map_.resolution();
    coarse_threshold_ = reference_disc_ - (std::numbers::sqrt2 / 2.0 - 0.5) * r;
    coarse_width_ = (map_.width() + factor_ - 1) / factor_;
    coarse_height_ = (map_.height() + factor_ - 1) / factor_;
    coarse_blocked_.assign(static_cast<std::size_t>(coarse_width_) * static_cast<std::size_t>(coarse_height_), 1);
    for (int j = 0; j < map_.height(); ++j)
      for (int i = 0; i < map_.width(); ++i)
        if (!(map_.clearance(i, j) < coarse_threshold_))
          coarse_blocked_[static_cast<std::size_t>(j / factor_) * static_cast<std::size_t>(coarse_width_) + i / factor_] = 0;
  }

  void start_grid_search() {
    const std::size_t n = coarse_blocked_.size();
    grid_distance_.assign(n, std::numeric_limits<double>::infinity());
    grid_closed_.assign(n, 0);
    grid_open_ = {};
    const std::size_t g = static_cast<std::size_t>(goal_.y() / factor_) * static_cast<std::size_t>(coarse_width_) +
                          static_cast<std::size_t>(goal_.x() / factor_);
    grid_distance_[g] = 0.0;
    grid_open_.push({0.0, static_cast<int>(g)});
  }

  void settle_next() {
    const auto [d, c] = grid_open_.top();
    grid_open_.pop();
    if (grid_closed_[static_cast<std::size_t>(c)]) return;
    grid_closed_[static_cast<std::size_t>(c)] = 1;
    const int w = coarse_width_;
    const int i = c % w, j = c / w;
    const double side = factor_ * map_.resolution();
    static constexpr int di[8] = {1, -1, 0, 0, 1, 1, -1, -1}, dj[8] = {0, 0, 1, -1, 1, -1, 1, -1};
    for (int n = 0; n < 8; ++n) {
      const int a = i + di[n], b = j + dj[n];
      if (a < 0 || b < 0 || a >= coarse_width_ || b >= coarse_height_) continue;
      const std::size_t t = static_cast<std::size_t>(b) * static_cast<std::size_t>(w) + a;
      if (coarse_blocked_[t]) continue;
      const double nd = d + (n < 4 ? 1.0 : std::numbers::sqrt2) * side;
      if (nd < grid_distance_[t]) {
        grid_distance_[t] = nd;
        grid_open_.push({nd, static_cast<int>(t)});
      }
    }
  }

  void extract(int id, LatticePath& out) const {
    std::vector<int> chain;
    for (int v = id; v >= 0; v = nodes_[static_cast<std::size_t>(v)].parent) chain.push_back(v);
    std::reverse(chain.begin(), chain.end());
    for (std::size_t n = 0; n < chain.size(); ++n) {
      const Node& node = nodes_[static_cast<std::size_t>(chain[n])];
      out.states.push_back(node.state);
      if (n == 0) {
        out.poses.push_back(pose_of(node.state));
        continue;
      }
      const Node& parent = nodes_[static_cast<std::size_t>(chain[n - 1])];
      const MotionPrimitive& p = primitives_.from(parent.state.z())[static_cast<std::size_t>(node.primitive)];
      out.primitives.push_back(node.primitive);
      out.cost += p.cost;
      out.length += p.length;
      const Eigen::Vector2d base = map_.cell_center(parent.state.x(), parent.state.y());
      for (std::size_t i = 1; i < p.poses.size(); ++i)
        out.poses.emplace_back(base.x() + p.poses[i].x(), base.y() + p.poses[i].y(), p.poses[i].z());
      if (p.curve)
        out.curves.push_back(curves::CurvePath::car(p.curve->family(), pose_of(parent.state), p.curve->radius(),
                                                    p.curve->segments()));
    }
  }

  collision::OccupancyGrid map_;
  PrimitiveSet primitives_;
  std::vector<collision::ConvexPiece> pieces_;
  int table_cells_;
  int K_ = 0;
  double bounding_radius_ = 0.0, reference_disc_ = 0.0;
  struct Span {
    int row, lo, hi;  // cells lo..hi of row `row`, relative to the start cell
  };
  std::vector<Span> spans_;
  std::vector<std::vector<int>> swath_offsets_;  // per heading: each primitive's first span, then the end
  std::vector<int> first_primitive_;             // per heading: the number of primitives of lower headings
  std::vector<double> swath_radius_;             // per primitive: farthest swath cell centre (m)
  std::vector<std::vector<float>> tables_;       // h_curve per goal heading modulo a quarter turn

  // Per query.
  Eigen::Vector3i goal_ = Eigen::Vector3i::Zero();
  std::vector<int> goal_headings_;        // the goal set's headings at goal_'s cell
  std::vector<bool> goal_heading_mask_;   // by heading
  double weight_ = 1.0;
  bool use_curve_ = true, use_grid_ = true;
  std::vector<Node> nodes_;
  detail::FlatIndexMap index_;
  std::priority_queue<Entry, std::vector<Entry>, Later> open_;
  std::vector<int> incons_;
  int iteration_ = 0, goal_id_ = -1;
  std::chrono::steady_clock::time_point deadline_;
  LatticePath analytic_path_;
  int factor_ = 1, coarse_width_ = 0, coarse_height_ = 0;
  double coarse_threshold_ = 0.0;
  std::vector<std::uint8_t> coarse_blocked_;
  std::vector<double> grid_distance_;
  std::vector<std::uint8_t> grid_closed_;
  std::priority_queue<std::pair<double, int>, std::vector<std::pair<double, int>>, std::greater<>> grid_open_;
};

}  // namespace kinoplan::planners
