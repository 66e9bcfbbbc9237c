#pragma once
/// \file sst.hpp
/// SST, the Stable Sparse RRT (Li, Littlefield, Bekris, "Asymptotically optimal sampling-based
/// kinodynamic planning", IJRR 2016, Algorithm 6): a kinodynamic planner that needs no steering
/// function, only forward simulation, and whose best cost converges to near the optimum
/// (asymptotically delta-robustly near-optimal) while the tree stays sparse. A planner of the
/// family of Section 14.4 (the general framework of Section 14.3.4 with a random LPM):
///
///     V_active <- {x_I}; V_inactive <- {}; S <- {s_0 = x_I}, rep(s_0) = x_I
///     for i = 1 to k:
///       x_sel <- BEST_NEAR(V_active, alpha(i), delta_BN)        lowest cost-to-come within delta_BN
///       x_new <- MONTE_CARLO_PROP(x_sel)                       random u in U, random duration
///       if the motion x_sel -> x_new is violation-free and LOCALLY_BEST(x_new, S, delta_s):
///         add x_new (edge from x_sel) to V_active
///         PRUNE_DOMINATED(x_new)                               the old representative leaves
///
/// - alpha(i): uniform in the sample bounds, with probability goal_bias inside X_G (as in the RDT
///   and OMPL's SST).
/// - BEST_NEAR: among the active nodes within selection_radius (delta_BN) of alpha(i) the one of
///   least cost-to-come (ties: the nearer, then the older); none within delta_BN: the nearest
///   active node. Nodes are in one nn::KdTree under the topology metric; a node leaving V_active
///   is removed from its answers by KdTree::deactivate.
/// - MONTE_CARLO_PROP: u uniform in U (random_control, rdt.hpp: U_d when U is finite), held for a
///   uniformly random number of integration steps in 1 .. Delta t / h (primitive_duration /
///   step), RK4 with the fixed step h. The motion is cut at the first state in X_G (the goal is
///   checked on every step); every step's motion up to there is checked (the checker's
///   valid_prefix, equal to segment_valid step by step), after the cheaper branch-and-bound and
///   LOCALLY_BEST tests; a motion with a violation anywhere is discarded (the paper keeps only
///   collision-free propagations; nothing is clipped).
/// - Witnesses S with pruning radius delta_s (pruning_radius): x_new is locally the best when its
///   nearest witness is farther than delta_s (x_new becomes a new witness) or the witness's
///   representative costs more than x_new. The representative it replaces becomes inactive
///   (kept while it has children, since their trajectories run through it); an inactive leaf is
///   removed from the tree, and so on up while the parent becomes an inactive leaf. Removed nodes
///   keep their storage (ids stay stable), they just leave the tree.
/// - One departure from the paper (and OMPL): a motion into X_G that costs less than the best
///   solution is kept even when it is not locally the best, as an inactive leaf that represents no
///   region. Otherwise a region larger than X_G whose cheaper representative lies outside X_G
///   discards a better solution (parallel parking's X_G reaches only 0.15 in y and 0.1 rad in
///   theta from its centre). Nothing is ever extended from a node in X_G anyway: its children
///   cost more than the solution it gives.
/// - Scale of the radii: OMPL's defaults (0.2, 0.1) suit unit-sized spaces; in the 12-40 m worlds
///   of the built-in scenarios they leave almost every node its own witness and convergence is
///   RRT-like (point_mass_polygons: ~120000 of ~250000 propagations kept after 4 s). Ours default
///   to (0.7, 0.15), measured best over the seven benchmark scenarios (docs/planners.md "SST's
///   radii"). delta_s must stay below the reach of one propagation from x_I, or x_I's region
///   (whose representative x_I costs 0) swallows every child and the tree never grows; and a
///   large delta_s costs completeness where the solution has little clearance (parallel parking).
/// - Branch and bound: a new node whose cost-to-come is not below the best verified solution's
///   cost cannot lead to a better one (costs only grow along the tree) and is discarded.
/// - Cost: the duration of the action trajectory (time from x_I), cost-to-come = sum of edge
///   durations.
/// - Anytime: each node reaching X_G with a cost below the best so far is verified (verify.hpp:
///   re-simulated from x_I, re-checked, final state in X_G) and, if verified, becomes the
///   solution: it is recorded in result.solutions and passed to options.on_solution. The search
///   goes on until the time or iteration limit (or cancellation), or stops at the first solution
///   with stop_at_first_solution. The returned plan is the best verified one. Without one, the
///   plan to the node of the tree nearest X_G (Goal::distance) is returned (exact = false),
///   re-simulated and re-checked as well.
///
/// Deterministic: one seeded std::mt19937_64 drives every random choice, and nearest-neighbour
/// ties go to the older node; only the time limit and cancellation depend on the clock. The hot
/// loop makes no virtual calls and does not allocate per state (buffers are reused; nodes and
/// KdTree points are appended, amortised).

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "kinoplan/collision/segment.hpp"
#include "kinoplan/core/concepts.hpp"
#include "kinoplan/core/errors.hpp"
#include "kinoplan/core/goal.hpp"
#include "kinoplan/core/sampler.hpp"
#include "kinoplan/core/topology.hpp"
#include "kinoplan/nn/kdtree.hpp"
#include "kinoplan/planners/common.hpp"
#include "kinoplan/planners/extend.hpp"
#include "kinoplan/planners/rdt.hpp"
#include "kinoplan/planners/verify.hpp"
#include "kinoplan/sim/integrators.hpp"

namespace kinoplan::planners {
namespace detail {

/// The planner state of one sst() run. Public for tests: after run(), witness_states() and
/// active_states() expose the witness set S and V_active.
template <System S, class Checker>
class SstRun {
public:
  using State = typename S::State;
  using Action = typename S::Action;
  static constexpr const char* where = "sst";

  SstRun(const S& sys, const Checker& checker, const State& start, const Goal& goal,
         const collision::StateBounds& sample_bounds, const PlannerOptions& options)
      : sys_(sys), checker_(checker), goal_(goal), options_(options), clock_(options_),
        sampler_(sample_topology(sys.topology(), sample_bounds, where), options.seed), nodes_kd_(metric_topology(sys.topology(), options)),
        witness_kd_(metric_topology(sys.topology(), options)) {
    require_random_controls(sys.action_set(), where);
    max_steps_ = options.primitive_steps();
    path_.assign(static_cast<std::size_t>(max_steps_ + 1), zero_vector<State>(sys.state_dim()));
    Node root;
    root.state = start;
    root.action = zero_vector<Action>(sys.action_dim());
    add_node(root);
    witness_kd_.add(start);
    witness_rep_.push_back(0);
    best_distance_ = goal_.distance(start);
  }

  PlanResult<S> run() {
    PlanResult<S> result;
    if (goal_.contains(nodes_[0].state)) try_solution(0, result);
    std::string why = result.exact && options_.stop_at_first_solution ? "goal reached" : "";
    while (why.empty()) {
      why = clock_.stop_reason(stats_, static_cast<std::uint64_t>(alive_), result.exact ? 0.0 : best_distance_,
                               best_cost());
      if (!why.empty()) break;
      ++stats_.iterations;
      const State alpha = goal_biased_sample<State>(goal_, options_.goal_bias, sampler_).alpha;
      const int selected = best_near(alpha);
      if (selected < 0) {  // cannot happen (x_I stays active: no node costs less), kept for safety
        why = "no extensible point left";
        break;
      }
      const int added = extend(selected);
      if (added >= 0 && reached_goal_ && nodes_[static_cast<std::size_t>(added)].cost < best_steps_) {
        if (try_solution(added, result) && options_.stop_at_first_solution) why = "goal reached";
      }
    }
    if (!result.exact) approximate(result, why);
    result.message = why;
    stats_.nodes = static_cast<std::uint64_t>(alive_);
    result.tree = export_tree();
    clock_.finish(result, stats_, best_distance_);
    return result;
  }

  /// The witness set S (after run()).
  std::vector<State> witness_states() const {
    std::vector<State> out;
    for (int w = 0; w < witness_kd_.size(); ++w) out.push_back(State(witness_kd_.point(w)));
    return out;
  }
  /// For each witness, the state of its representative (every witness has one after run()).
  std::vector<State> representative_states() const {
    std::vector<State> out;
    for (const int r : witness_rep_) out.push_back(nodes_[static_cast<std::size_t>(r)].state);
    return out;
  }
  /// The states of V_active with their cost-to-come.
  std::vector<std::pair<State, double>> active_states() const {
    std::vector<std::pair<State, double>> out;
    for (const Node& n : nodes_)
      if (n.active) out.emplace_back(n.state, static_cast<double>(n.cost) * options_.step);
    return out;
  }

private:
  struct Node {
    State state;
    Action action;       // held along the edge from the parent
    int parent = -1;
    int steps = 0;       // the edge lasts steps * h
    // Cost-to-come, the time from x_I, in integration steps: exact, so that equal costs compare
    // equal (a sum of durations in floating point would make rounding "improvements").
    std::int64_t cost = 0;
    int children = 0;    // children still in the tree
    bool active = true;  // in V_active (else in V_inactive, or removed)
    bool alive = true;   // in the tree (V_active or V_inactive)
  };

  int add_node(const Node& node) {
    const int id = nodes_kd_.add(node.state);  // ids of nodes_kd_ are node indices
    nodes_.push_back(node);
    if (node.parent >= 0) ++nodes_[static_cast<std::size_t>(node.parent)].children;
    ++alive_;
    return id;
  }

  // BEST_NEAR of Li et al. (Algorithm 6, Best_First_Selection_SST).
  int best_near(const State& alpha) {
    nodes_kd_.within_radius(alpha, options_.selection_radius, near_);
    if (near_.empty()) return nodes_kd_.nearest(alpha).id;
    int best = near_.front().id;  // sorted by distance, ties by id: the first of least cost wins
    for (const nn::Neighbor& n : near_)
      if (nodes_[static_cast<std::size_t>(n.id)].cost < nodes_[static_cast<std::size_t>(best)].cost) best = n.id;
    return best;
  }

  // MONTE_CARLO_PROP from node `from`, the validity check, LOCALLY_BEST and PRUNE_DOMINATED.
  // Returns the new node or -1; reached_goal_ tells whether it lies in X_G.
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
    // The motion is cut at its first state in X_G. The cheap rejections (branch and bound, then
    // LOCALLY_BEST) come before the collision check: they do not depend on it, so the tree is the
    // same as when checking first, with fewer checks.
    int kept = steps;
    for (int k = 1; k <= steps; ++k)
      if (goal_.contains(path_[static_cast<std::size_t>(k)])) {
        kept = k;
        reached_goal_ = true;
        break;
      }
    const State& x_new = path_[static_cast<std::size_t>(kept)];
    const std::int64_t cost = nodes_[static_cast<std::size_t>(from)].cost + kept;
    if (cost >= best_steps_) return -1;  // branch and bound
    // LOCALLY_BEST (Is_Node_Locally_the_Best_SST).
    const nn::Neighbor witness = witness_kd_.nearest(x_new);
    const bool new_witness = witness.distance > options_.pruning_radius;
    bool locally_best = true;
    if (!new_witness) {
      const int peer = witness_rep_[static_cast<std::size_t>(witness.id)];
      locally_best = peer < 0 || cost < nodes_[static_cast<std::size_t>(peer)].cost;
    }
    // A motion into X_G below the best cost is a better solution even when a cheaper node outside
    // X_G represents its region (delta_s larger than X_G): it is kept as an inactive leaf that
    // represents nothing, rather than lost as in Li et al.'s and OMPL's SST.
    if (!locally_best && !reached_goal_) return -1;
    // The whole motion must be violation-free (the checker's valid_prefix: one clearance per
    // state, shared by the two segments meeting there).
    const int valid = detail::valid_prefix(checker_, path_.data(), kept);
    stats_.collision_checks += static_cast<std::uint64_t>(std::min(std::max(valid, 0) + 1, kept));
    if (valid < kept) return -1;
    Node node;
    node.state = x_new;
    node.action = u;
    node.parent = from;
    node.steps = kept;
    node.cost = cost;
    node.active = locally_best;
    const int id = add_node(node);
    best_distance_ = std::min(best_distance_, goal_.distance(x_new));
    if (!locally_best) {  // the solution candidate in X_G: selectable by no query, in no region
      nodes_kd_.deactivate(id);
      return id;
    }
    int region = witness.id;
    if (new_witness) {
      region = witness_kd_.add(x_new);
      witness_rep_.push_back(-1);
    }
    // PRUNE_DOMINATED (Prune_Dominated_Nodes_SST): the old representative leaves V_active;
    // inactive leaves leave the tree, up the branch.
    int peer = witness_rep_[static_cast<std::size_t>(region)];
    witness_rep_[static_cast<std::size_t>(region)] = id;
    if (peer >= 0) {
      Node& p = nodes_[static_cast<std::size_t>(peer)];
      p.active = false;
      nodes_kd_.deactivate(peer);
    }
    while (peer >= 0) {
      Node& p = nodes_[static_cast<std::size_t>(peer)];
      if (p.active || !p.alive || p.children > 0) break;
      p.alive = false;
      --alive_;
      ++removed_;
      const int parent = p.parent;
      if (parent >= 0) --nodes_[static_cast<std::size_t>(parent)].children;
      peer = parent;
    }
    return id;
  }

  double best_cost() const {
    return best_steps_ == std::numeric_limits<std::int64_t>::max() ? std::numeric_limits<double>::infinity()
                                                                    : static_cast<double>(best_steps_) * options_.step;
  }

  // The edges root -> v.
  std::vector<std::pair<Action, int>> edges_to(int v) const { return node_edges(nodes_, v); }  // verify.hpp

  // Section 14.3.4 step 5: node v (in X_G) becomes the solution only if its re-simulated plan is
  // valid and ends in X_G (rounding may put it just outside; then the search goes on).
  bool try_solution(int v, PlanResult<S>& result) {
    if (!accept_solution(sys_, checker_, goal_, nodes_[0].state, edges_to(v), options_.step, result, clock_.start(),
                         options_, stats_))
      return false;
    best_steps_ = nodes_[static_cast<std::size_t>(v)].cost;
    return true;
  }

  // No verified solution: the plan to the node of the tree nearest X_G, when it is not the root.
  void approximate(PlanResult<S>& result, std::string& why) const {
    int best = 0;
    double best_d = goal_.distance(nodes_[0].state);
    for (std::size_t v = 1; v < nodes_.size(); ++v) {
      if (!nodes_[v].alive) continue;
      const double d = goal_.distance(nodes_[v].state);
      if (d < best_d) {
        best_d = d;
        best = static_cast<int>(v);
      }
    }
    if (best == 0) return;
    approximate_solution(sys_, checker_, goal_, nodes_[0].state, edges_to(best), options_.step, result, why);
  }

  // The tree of the nodes still in it (V_active and V_inactive), root first, renumbered.
  PlanTree<State, Action> export_tree() const {
    std::vector<int> index(nodes_.size(), -1), order;
    order.reserve(static_cast<std::size_t>(alive_));
    for (std::size_t v = 0; v < nodes_.size(); ++v)
      if (nodes_[v].alive) {
        index[v] = static_cast<int>(order.size());
        order.push_back(static_cast<int>(v));
      }
    const auto node = [&](int i) -> const Node& { return nodes_[static_cast<std::size_t>(order[static_cast<std::size_t>(i)])]; };
    return export_primitive_tree(
        sys_, options_.step, static_cast<int>(order.size()), [&](int i) -> const State& { return node(i).state; },
        [&](int i) { return node(i).parent < 0 ? -1 : index[static_cast<std::size_t>(node(i).parent)]; },
        [&](int i) -> const Action& { return node(i).action; }, [&](int i) { return node(i).steps; });
  }

  const S& sys_;
  const Checker& checker_;
  const Goal& goal_;
  PlannerOptions options_;
  RunClock<S> clock_;  // rdt.hpp
  RandomSampler<State> sampler_;
  nn::KdTree<State::RowsAtCompileTime> nodes_kd_;    // all nodes; inactive ones deactivated
  nn::KdTree<State::RowsAtCompileTime> witness_kd_;  // the witness set S
  std::vector<Node> nodes_;
  std::vector<int> witness_rep_;  // per witness: its representative node (-1 only transiently)
  std::vector<nn::Neighbor> near_;
  std::vector<State> path_;  // (max_steps + 1) states of the current propagation
  int max_steps_ = 1;
  int alive_ = 0;
  std::uint64_t removed_ = 0;
  bool reached_goal_ = false;
  std::int64_t best_steps_ = std::numeric_limits<std::int64_t>::max();  // of the best solution
  double best_distance_ = std::numeric_limits<double>::infinity();
  PlannerStats stats_;
};

}  // namespace detail

/// Plans with SST (see the file comment) from `start` to `goal` for system `sys` with validity
/// checker `checker`, drawing samples in `sample_bounds` (finite for every real coordinate).
/// The action set must allow random controls (U finite or its box bounded).
///
/// Throws kinoplan::invalid_argument ("sst: ...") on bad options (PlannerOptions::validate), a
/// start of the wrong dimension, non-finite or not valid, a goal of another dimension, bad sample
/// bounds or an unbounded action set.
template <System S, class Checker>
  requires PlanningChecker<Checker, S>
PlanResult<S> sst(const S& sys, const Checker& checker, const typename S::State& start, const Goal& goal,
                  const collision::StateBounds& sample_bounds, const PlannerOptions& options = {}) {
  const typename S::State x0 = detail::checked_start(sys, checker, start, goal, options, "sst");  // rdt.hpp
  detail::SstRun<S, Checker> run(sys, checker, x0, goal, sample_bounds, options);
  return run.run();
}

}  // namespace kinoplan::planners
