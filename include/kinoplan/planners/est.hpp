#pragma once
/// \file est.hpp
/// EST, the expansive space tree under differential constraints (Hsu, Latombe, Motwani; the
/// extension of the expansive space planner of Section 5.4.4 mentioned in Section 14.4.4, as in
/// OMPL's control::EST): the tree is grown from nodes where it is sparse.
///
///     G.init(x_I)
///     for i = 1 to k:
///       x <- a node chosen with probability inversely proportional to the local density
///       u <- uniform in U; n <- uniform in 1 .. Delta t / h
///       apply u from x for n steps of h, keep the violation-free prefix, cut at X_G
///       G.add_vertex(x_new); G.add_edge(u, steps)
///     until a new state lies in X_G
///
/// - Local density: a hashed grid over a projection of the state. The projection is the first 3
///   real and angle coordinates of the configuration (kappa, the first coordinates of the state:
///   positions and headings; quaternion blocks skipped), or else the first real coordinates of
///   the state, or else its first angles. The heading matters: over (x, y) alone the car of the
///   empty scenario fills the goal's position box with 3000 nodes of the wrong heading (random
///   controls turn it slowly), over (x, y, theta) cells of unseen headings are expanded first.
///   Cells have edge density_cell_size, or (0, the default) 1/20 of each projected coordinate's
///   sample range (an angle's: 2 pi / 20). A cell holding m nodes has weight 1/m: a cell is drawn
///   with probability proportional to its weight (a Fenwick tree of the weights, O(log cells)),
///   then a node uniformly in it; so a node's probability is ~ 1 / m^2 within the cell's share,
///   and sparse regions are expanded first (OMPL's weighting).
/// - Extension: a random control (random_control, rdt.hpp) for a uniformly random number of
///   steps in 1 .. primitive_duration / step, RK4 with step h; every step's motion is checked
///   with checker.segment_valid and the propagation stops at the first violation (the valid
///   prefix is kept when it has at least one step, OMPL's propagateWhileValid), and at the first
///   state in X_G (the goal is checked on every step).
/// - The random walk is slow with short primitives: with Delta t = 0.5 s the car needs ~600000
///   iterations for the empty scenario and does not leave the start's pocket of the forest in
///   650000; with Delta t = 2 s (1 .. 40 steps) 40000-100000 suffice (tests/cpp/test_sst.cpp).
/// - No goal bias and no metric: EST needs neither (goal_bias and the RDT options are ignored).
/// - Solution: the first node in X_G whose plan passes the re-simulation and re-check of
///   verify.hpp (Section 14.3.4 step 5); a refused one does not stop the search. Without one, the
///   plan to the node nearest X_G (Goal::distance) is returned, re-checked (exact = false).
///
/// Deterministic under the seed (one std::mt19937_64); the hot loop makes no virtual calls and
/// does not allocate per state (nodes, cell member lists and the hash map grow amortised; a new
/// cell is one map insertion).

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "kinoplan/collision/segment.hpp"
#include "kinoplan/core/concepts.hpp"
#include "kinoplan/core/errors.hpp"
#include "kinoplan/core/goal.hpp"
#include "kinoplan/core/sampler.hpp"
#include "kinoplan/core/topology.hpp"
#include "kinoplan/planners/common.hpp"
#include "kinoplan/planners/rdt.hpp"
#include "kinoplan/planners/sst.hpp"
#include "kinoplan/planners/verify.hpp"
#include "kinoplan/sim/integrators.hpp"

namespace kinoplan::planners {
namespace detail {

/// A discrete distribution over a growing list of non-negative weights: add, update and sample
/// in O(log n) (a Fenwick tree of partial sums). Sampling with the same uniform variate over the
/// same history gives the same index.
class WeightedIndex {
public:
  int size() const { return static_cast<int>(weights_.size()); }
  double total() const { return total_; }
  double weight(int i) const { return weights_[static_cast<std::size_t>(i)]; }

  int add(double w) {
    const int i = size();
    weights_.push_back(0.0);
    if (weights_.size() > partial_.size()) {  // grow: rebuild the partial sums at twice the size
      partial_.assign(std::max<std::size_t>(16, 2 * partial_.size()), 0.0);
      for (std::size_t j = 0; j < weights_.size(); ++j) add_partial(j, weights_[j]);
    }
    set(i, w);
    return i;
  }
  void set(int i, double w) {
    const double delta = w - weights_[static_cast<std::size_t>(i)];
    weights_[static_cast<std::size_t>(i)] = w;
    total_ += delta;
    add_partial(static_cast<std::size_t>(i), delta);
  }
  /// The index i with prefix(i) <= r < prefix(i + 1) for r = u * total, u in [0, 1).
  int sample(double u) const {
    double r = u * total_;
    std::size_t pos = 0;  // 1-based Fenwick position reached
    std::size_t step = 1;
    while (step * 2 <= partial_.size()) step *= 2;
    for (; step > 0; step /= 2)
      if (pos + step <= partial_.size() && partial_[pos + step - 1] <= r) {
        pos += step;
        r -= partial_[pos - 1];
      }
    // Rounding of the partial sums: stay on an index of positive weight.
    std::size_t i = std::min(pos, weights_.size() - 1);
    while (i > 0 && weights_[i] <= 0.0) --i;
    return static_cast<int>(i);
  }

private:
  void add_partial(std::size_t i, double delta) {
    for (std::size_t p = i + 1; p <= partial_.size(); p += p & (~p + 1)) partial_[p - 1] += delta;
  }
  std::vector<double> weights_;
  std::vector<double> partial_;
  double total_ = 0.0;
};

/// The planner state of one est() run.
template <System S, class Checker>
class EstRun {
public:
  using State = typename S::State;
  using Action = typename S::Action;
  static constexpr const char* where = "est";

  EstRun(const S& sys, const Checker& checker, const State& start, const Goal& goal,
         const collision::StateBounds& sample_bounds, const PlannerOptions& options)
      : sys_(sys), checker_(checker), goal_(goal), options_(options), clock_(options_),
        sampler_(sample_topology(sys.topology(), sample_bounds, where), options.seed) {
    require_random_controls(sys.action_set(), where);
    choose_projection(sample_topology(sys.topology(), sample_bounds, where));
    max_steps_ = options.primitive_steps();
    path_.assign(static_cast<std::size_t>(max_steps_ + 1), zero_vector<State>(sys.state_dim()));
    Node root;
    root.state = start;
    root.action = zero_vector<Action>(sys.action_dim());
    add_node(root);
    best_distance_ = goal_.distance(start);
  }

  PlanResult<S> run() {
    PlanResult<S> result;
    bool done = goal_.contains(nodes_[0].state) && try_solution(0, result);
    std::string why = done ? "goal reached" : "";
    while (!done) {
      why = clock_.stop_reason(stats_, static_cast<std::uint64_t>(nodes_.size()), best_distance_);
      if (!why.empty()) break;
      ++stats_.iterations;
      const int v = extend(select());
      if (v >= 0 && reached_goal_) {
        done = try_solution(v, result);
        if (done) why = "goal reached";
      }
    }
    if (!done) approximate(result, why);
    result.message = why;
    stats_.nodes = static_cast<std::uint64_t>(nodes_.size());
    result.tree = export_primitive_tree(
        sys_, options_.step, static_cast<int>(nodes_.size()),
        [&](int v) -> const State& { return nodes_[static_cast<std::size_t>(v)].state; },
        [&](int v) { return nodes_[static_cast<std::size_t>(v)].parent; },
        [&](int v) -> const Action& { return nodes_[static_cast<std::size_t>(v)].action; },
        [&](int v) { return nodes_[static_cast<std::size_t>(v)].steps; });
    clock_.finish(result, stats_, best_distance_);
    return result;
  }

  /// The state coordinates of the density grid's projection (for tests).
  std::vector<int> projection() const { return {projection_.begin(), projection_.begin() + projected_}; }
  /// The grid cell of x: its key (for tests).
  std::uint64_t cell_key(const State& x) const { return key(x); }
  /// Number of nodes in each cell, by cell index (for tests).
  std::vector<int> cell_sizes() const {
    std::vector<int> out;
    for (const auto& c : cells_) out.push_back(static_cast<int>(c.size()));
    return out;
  }

private:
  struct Node {
    State state;
    Action action;
    int parent = -1;
    int steps = 0;
  };

  static constexpr int key_bits = 21;  // per projected coordinate (3 x 21 bits in a 64-bit key)

  void choose_projection(const Topology& sampled) {
    const int n = sampled.dim();
    const int config_dim = static_cast<int>(sys_.configuration(zero_vector<State>(n)).size());
    const auto take = [&](int end, CoordinateKind kind) {
      for (int i = 0; i < end && projected_ < 3; ++i)
        if (sampled.kind(i) == kind) projection_[static_cast<std::size_t>(projected_++)] = i;
    };
    for (int i = 0; i < std::min(config_dim, n) && projected_ < 3; ++i)
      if (sampled.kind(i) != CoordinateKind::quaternion) projection_[static_cast<std::size_t>(projected_++)] = i;
      else i += 3;
    if (projected_ == 0) take(n, CoordinateKind::real);
    if (projected_ == 0) take(n, CoordinateKind::angle);
    if (projected_ == 0) check::fail(where, "the state has no real or angle coordinate for the density grid");
    for (int j = 0; j < projected_; ++j) {
      const int i = projection_[static_cast<std::size_t>(j)];
      const bool angle = sampled.kind(i) == CoordinateKind::angle;
      const double lo = angle ? -pi : sampled.lower(i);
      const double range = angle ? 2.0 * pi : sampled.upper(i) - lo;
      origin_[static_cast<std::size_t>(j)] = lo;
      double size = options_.density_cell_size > 0.0 ? options_.density_cell_size : range / 20.0;
      if (!(size > 0.0)) size = 1.0;  // a degenerate sample range
      inverse_size_[static_cast<std::size_t>(j)] = 1.0 / size;
    }
  }

  std::uint64_t key(const State& x) const {
    std::uint64_t k = 0;
    constexpr double limit = static_cast<double>(1 << (key_bits - 1));
    for (int j = 0; j < projected_; ++j) {
      const auto u = static_cast<std::size_t>(j);
      const double c = std::clamp(std::floor((x(projection_[u]) - origin_[u]) * inverse_size_[u]), -limit, limit - 1);
      k = (k << key_bits) | static_cast<std::uint64_t>(static_cast<std::int64_t>(c + limit));
    }
    return k;
  }

  void add_node(const Node& node) {
    const int id = static_cast<int>(nodes_.size());
    nodes_.push_back(node);
    const auto [it, inserted] = cell_of_.try_emplace(key(node.state), static_cast<int>(cells_.size()));
    if (inserted) {
      cells_.emplace_back();
      weights_.add(0.0);
    }
    std::vector<int>& members = cells_[static_cast<std::size_t>(it->second)];
    members.push_back(id);
    weights_.set(it->second, 1.0 / static_cast<double>(members.size()));
  }

  int select() {
    const int cell = weights_.sample(sampler_.uniform());
    const std::vector<int>& members = cells_[static_cast<std::size_t>(cell)];
    const auto j = std::min(members.size() - 1,
                            static_cast<std::size_t>(sampler_.uniform() * static_cast<double>(members.size())));
    return members[j];
  }

  int extend(int from) {
    reached_goal_ = false;
    const Action u = random_control<Action>(sys_.action_set(), [this] { return sampler_.uniform(); });
    const int steps =
        1 + std::min(max_steps_ - 1, static_cast<int>(sampler_.uniform() * static_cast<double>(max_steps_)));
    const State x0 = nodes_[static_cast<std::size_t>(from)].state;
    path_[0] = x0;
    RK4 integrator;
    integrator.integrate(sys_, x0, u, steps * options_.step, steps,
                         [this](int k, const State& xk) { path_[static_cast<std::size_t>(k)] = xk; });
    stats_.propagations += static_cast<std::uint64_t>(steps);
    int kept = 0;
    for (int k = 1; k <= steps; ++k) {
      ++stats_.collision_checks;
      if (!checker_.segment_valid(path_[static_cast<std::size_t>(k - 1)], path_[static_cast<std::size_t>(k)])) break;
      kept = k;
      if (goal_.contains(path_[static_cast<std::size_t>(k)])) {
        reached_goal_ = true;
        break;
      }
    }
    if (kept == 0) return -1;
    Node node;
    node.state = path_[static_cast<std::size_t>(kept)];
    node.action = u;
    node.parent = from;
    node.steps = kept;
    add_node(node);
    const int v = static_cast<int>(nodes_.size()) - 1;
    const double d = goal_.distance(node.state);
    if (d < best_distance_) {
      best_distance_ = d;
      best_node_ = v;
    }
    return v;
  }

  std::vector<std::pair<Action, int>> edges_to(int v) const { return node_edges(nodes_, v); }  // verify.hpp

  bool try_solution(int v, PlanResult<S>& result) {
    return accept_solution(sys_, checker_, goal_, nodes_[0].state, edges_to(v), options_.step, result, clock_.start(),
                           options_, stats_);
  }

  void approximate(PlanResult<S>& result, std::string& why) const {
    if (best_node_ == 0) return;
    approximate_solution(sys_, checker_, goal_, nodes_[0].state, edges_to(best_node_), options_.step, result, why);
  }

  const S& sys_;
  const Checker& checker_;
  const Goal& goal_;
  PlannerOptions options_;
  RunClock<S> clock_;  // rdt.hpp
  RandomSampler<State> sampler_;
  std::array<int, 3> projection_{};
  std::array<double, 3> origin_{};
  std::array<double, 3> inverse_size_{};
  int projected_ = 0;
  std::vector<Node> nodes_;
  std::unordered_map<std::uint64_t, int> cell_of_;
  std::vector<std::vector<int>> cells_;
  WeightedIndex weights_;
  std::vector<State> path_;
  int max_steps_ = 1;
  int best_node_ = 0;
  bool reached_goal_ = false;
  double best_distance_ = std::numeric_limits<double>::infinity();
  PlannerStats stats_;
};

}  // namespace detail

/// Plans with EST (see the file comment) from `start` to `goal`; `sample_bounds` give the extent
/// of the density grid (finite for every real coordinate). The action set must allow random
/// controls. Throws kinoplan::invalid_argument ("est: ...") as sst() does.
template <System S, class Checker>
  requires PlanningChecker<Checker, S>
PlanResult<S> est(const S& sys, const Checker& checker, const typename S::State& start, const Goal& goal,
                  const collision::StateBounds& sample_bounds, const PlannerOptions& options = {}) {
  const typename S::State x0 = detail::checked_start(sys, checker, start, goal, options, "est");
  detail::EstRun<S, Checker> run(sys, checker, x0, goal, sample_bounds, options);
  return run.run();
}

}  // namespace kinoplan::planners
