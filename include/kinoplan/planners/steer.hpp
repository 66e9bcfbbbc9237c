#pragma once
/// \file steer.hpp
/// Sampling-based planners that connect states exactly with a steering function (Section 14.4.4:
/// "If the BVP can be solved efficiently, then RRTs and PRMs can be used directly"; the steering
/// methods of Section 15.5 via the optimal curves of Section 15.3, and the time-optimal double
/// integrator: planners/steering.hpp).
///
/// - rrt_steer ("rrt-steer"): the RRT of Figure 14.19 (Section 5.5) whose LPM is the steering
///   function: NEAREST by the steering cost (the optimal cost-to-go without obstacles, the metric
///   that Section 14.4.3 "Distance function issues" recommends: "use length of the shortest path
///   from q to q'"), the edge steered exactly toward alpha(i), cut at max_edge_duration, cut at
///   its first state in X_G, and when it runs into X_obs only part of its collision-free prefix is
///   kept (obstacle_fraction, L2358).
/// - prm_steer ("prm-steer"): the sampling-based roadmap of Section 5.6 with the steering function
///   as its LPM ("Sampling-based roadmap planners", Section 14.4.4): collision-free samples of the
///   sample bounds (and, with probability goal_bias, of X_G) joined to their k nearest by exact
///   edges, k = ceil(2 e log n) (the PRM* rule of Karaman and Frazzoli, k > e (1 + 1/d)). The
///   graph is directed (the Dubins car cannot drive an edge backwards); for the symmetric families
///   an edge checked one way is also used the other way, driven in reverse. It grows until x_I
///   reaches a vertex in X_G, and Dijkstra's algorithm gives the shortest path.
/// - rrt_star_steer ("rrt*-steer"): RRT* (Karaman and Frazzoli, IJRR 2011, k-nearest variant)
///   with exact steering: the new state is the end of the edge from the nearest vertex toward
///   alpha(i) (cut at eta = max_edge_duration), its parent the one of least cost-to-come among
///   its near set with a collision-free edge (the 16 cheapest are tried; all for a state in X_G),
///   then the near set is rewired through it where that lowers their cost. When no tried edge
///   reaches the new state, it is moved back along the edge from the nearest vertex as in
///   rrt-steer (part of the collision-free prefix), so that RRT* explores at least like the RRT.
///   The near set is the 4 k nearest under the topology metric, k = ceil(2 e log n): the steering
///   cost is anisotropic (a car's sideways neighbour is far), so the k topology-nearest hold few
///   cheap parents; with k alone the tree's costs stayed about 3.5% above the optima in the empty
///   world (tests/cpp/test_steer.cpp), with 4 k within 1%. Costs are durations. Anytime: every
///   improvement of the best verified solution is recorded (result.solutions, on_solution) until
///   the time or iteration limit (or the first, with stop_at_first_solution).
///
/// Neighbours: the candidates are the nearest under the weighted topology metric (nn::KdTree),
/// ranked then by the exact steering cost (for NEAREST, among the 16 nearest). Edges: simulated
/// from the edge's start with RK4 and step h exactly as kinoplan::simulate divides them (each
/// segment of duration d in ceil(d / h) equal substeps: durations need not be multiples of h),
/// each substep checked with checker.segment_valid (the certified segment check of
/// collision/segment.hpp). Every plan is re-simulated from x_I and re-checked with
/// checker.trajectory_valid and Goal::contains before it is returned (verify.hpp); rrt-steer's
/// vertices are the simulated edge ends, so the re-simulation reproduces its checked states
/// exactly; PRM and RRT* vertices are the sampled states themselves (edges end there up to the
/// integrator's error), and a plan that fails the re-check is refused and the search goes on.
///
/// For a system without a steering function the planners throw kinoplan::invalid_argument
/// "<planner>: <system> has no exact steering function (...)"; the dispatch is at compile time
/// (has_steering_v), so plan() can be instantiated for every system. Deterministic under
/// options.seed (one std::mt19937_64; ties go to the smaller vertex id); only the time limit and
/// cancellation depend on the clock.

#include <Eigen/Core>
#include <algorithm>
#include <atomic>
#include <chrono>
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
#include "kinoplan/nn/kdtree.hpp"
#include "kinoplan/planners/common.hpp"
#include "kinoplan/planners/rdt.hpp"
#include "kinoplan/planners/steering.hpp"
#include "kinoplan/planners/verify.hpp"
#include "kinoplan/sim/integrators.hpp"
#include "kinoplan/sim/simulate.hpp"

namespace kinoplan::planners {
namespace detail {

/// What the steering planners share: problem, options, sampling, edge checking, verification.
template <System S, class Checker, class Steering>
class SteerCommon {
public:
  using State = typename S::State;
  using Action = typename S::Action;
  using Path = typename Steering::Path;
  using Clock = std::chrono::steady_clock;
  static constexpr int nearest_candidates = 16;

  SteerCommon(const char* where, const S& sys, const Checker& checker, const State& start, const Goal& goal,
              const collision::StateBounds& sample_bounds, const PlannerOptions& options)
      : where_(where), sys_(sys), checker_(checker), goal_(goal), options_(options),
        steering_(make_steering(sys, where)), start_time_(Clock::now()), start_(start),
        sampler_(sample_topology(sys.topology(), sample_bounds, where), options.seed),
        nn_(metric_topology(sys.topology(), options)) {}

protected:
  double elapsed() const { return std::chrono::duration<double>(Clock::now() - start_time_).count(); }

  /// The reason to stop before the next iteration, or nullptr.
  const char* stop_reason() {
    if (stats_.iterations >= options_.max_iterations) return "iteration limit";
    if (options_.cancel && options_.cancel->load(std::memory_order_relaxed)) return "cancelled";
    if (elapsed() >= options_.time_limit) return "time limit";
    return nullptr;
  }

  /// alpha(i): uniform in the sample bounds, with probability goal_bias uniform in X_G.
  State alpha() {
    return goal_biased_sample<State>(goal_, options_.goal_bias, sampler_).alpha;
  }

  /// Result of checking an edge.
  struct EdgeCheck {
    bool valid = false;      ///< every substep collision-free (up to the goal cut, if any)
    double free_time = 0.0;  ///< time of the last state of the collision-free prefix
    bool in_goal = false;    ///< stopped at a state in X_G (stop_in_goal)
    State end;               ///< the simulated final state of the whole maneuver (valid only)
  };

  /// Simulates m from x0 checking every substep with checker.segment_valid; with stop_in_goal,
  /// stops at the first substep state in X_G (free_time is then its time).
  EdgeCheck check_edge(const State& x0, const Path& m, bool stop_in_goal) {
    EdgeCheck out;
    bool collided = false;
    out.end = integrate_maneuver(sys_, x0, m, options_.step, stats_.propagations,
                                 [&](const State& a, const State& b, double t) {
                                   ++stats_.collision_checks;
                                   if (!checker_.segment_valid(a, b)) {
                                     collided = true;
                                     return false;
                                   }
                                   out.free_time = t;
                                   if (stop_in_goal && goal_.contains(b)) {
                                     out.in_goal = true;
                                     return false;
                                   }
                                   return true;
                                 });
    out.valid = !collided;
    return out;
  }

  /// The state reached by m from x0 (simulated as kinoplan::simulate does).
  State end_state(const State& x0, const Path& m) {
    return integrate_maneuver(sys_, x0, m, options_.step, stats_.propagations,
                              [](const State&, const State&, double) { return false; });
  }

  /// The `count` nearest vertices under the topology metric, then the one of least steering cost
  /// to (to_sample) or from `x`. Returns -1 with no vertex.
  int nearest_by_cost(const State& x, double& cost) {
    nn_.k_nearest(x, nearest_candidates, neighbors_);
    int best = -1;
    cost = std::numeric_limits<double>::infinity();
    for (const nn::Neighbor& n : neighbors_) {
      const double c = steering_.cost(states_[static_cast<std::size_t>(n.id)], x);
      if (c < cost || (c == cost && n.id < best)) {
        cost = c;
        best = n.id;
      }
    }
    return best;
  }

  /// k of the k-nearest rules: ceil(2 e log n) > e (1 + 1/d) log n for d >= 1.
  static int k_nearest_rule(std::size_t n) {
    return std::max(1, static_cast<int>(std::ceil(2.0 * 2.718281828459045 * std::log(static_cast<double>(n) + 1.0))));
  }

  /// Verifies the plan made of `edges` (root first) and, if valid and ending in X_G, makes it the
  /// solution. Returns whether it did.
  bool accept(const std::vector<Path>& edges, PlanResult<S>& result) {
    ActionTrajectoryOf<S> controls;
    for (const Path& p : edges) p.append_to(controls);
    return accept_controls(sys_, checker_, goal_, start_, std::move(controls), options_.step, result, start_time_,
                           options_, stats_);
  }

  /// The approximate plan (solved, not exact) along `edges`, when it re-checks valid.
  void approximate(const std::vector<Path>& edges, PlanResult<S>& result, std::string& why) {
    ActionTrajectoryOf<S> controls;
    for (const Path& p : edges) p.append_to(controls);
    bool in_goal = false;
    if (verify_controls(sys_, checker_, goal_, start_, std::move(controls), options_.step, result, in_goal)) {
      result.solved = true;
      result.exact = in_goal;
    } else {
      why = "verification failed: the re-simulated plan to the point nearest the goal is not valid (" + why + ")";
    }
  }

  /// The tree (vertex v's parent parent(v), edge path(v) from the parent's state) as a PlanTree:
  /// actions[v] is the first action of the edge, durations[v] its duration, and its swath the
  /// substep states strictly inside it, recomputed from the parent's state.
  template <class ParentOf, class PathOf>
  PlanTree<State, Action> export_tree(ParentOf&& parent, PathOf&& path) {
    PlanTree<State, Action> t;
    const std::size_t n = states_.size();
    t.states = states_;
    t.parents.reserve(n);
    t.actions.reserve(n);
    t.durations.reserve(n);
    t.swath_begin.reserve(n + 1);
    std::uint64_t unused = 0;
    for (std::size_t v = 0; v < n; ++v) {
      const int p = parent(static_cast<int>(v));
      t.parents.push_back(p);
      t.swath_begin.push_back(t.swath.size());
      if (p < 0) {
        t.actions.push_back(zero_vector<Action>(sys_.action_dim()));
        t.durations.push_back(0.0);
        continue;
      }
      const Path& m = path(static_cast<int>(v));
      t.actions.push_back(m.size > 0 ? Action(m.actions[0]) : zero_vector<Action>(sys_.action_dim()));
      const double total = m.duration();
      t.durations.push_back(total);
      integrate_maneuver(sys_, states_[static_cast<std::size_t>(p)], m, options_.step, unused,
                         [&](const State&, const State& b, double time) {
                           if (time < total) t.swath.push_back(b);
                           return true;
                         });
    }
    t.swath_begin.push_back(t.swath.size());
    stats_.swath_points = t.swath.size();
    return t;
  }

  /// Fills the statistics and times of the result and reports the end.
  void finish(PlanResult<S>& result, const std::string& why, double best_distance) {
    result.message = why;
    stats_.nodes = static_cast<std::uint64_t>(states_.size());
    stats_.time = elapsed();
    result.stats = stats_;
    result.time = stats_.time;
    progress_.finish(stats_.time, stats_.iterations, stats_.nodes,
                     result.exact ? result.cost : std::numeric_limits<double>::infinity(),
                     result.solved ? result.goal_distance : best_distance);
  }

  const char* where_;
  const S& sys_;
  const Checker& checker_;
  const Goal& goal_;
  PlannerOptions options_;
  Steering steering_;
  Clock::time_point start_time_;
  State start_;
  RandomSampler<State> sampler_;
  nn::KdTree<S::State::RowsAtCompileTime> nn_;
  std::vector<State> states_;
  std::vector<nn::Neighbor> neighbors_;
  PlannerStats stats_;
  ProgressReporter progress_{options_};
};

/// rrt-steer (see the file comment).
template <System S, class Checker, class Steering>
class RrtSteerRun : public SteerCommon<S, Checker, Steering> {
  using Base = SteerCommon<S, Checker, Steering>;
  using typename Base::Path;
  using typename Base::State;

public:
  using Base::Base;

  PlanResult<S> run() {
    PlanResult<S> result;
    add_vertex(this->start_, -1, Path{}, 0.0);
    std::string why;
    bool done = false;
    if (this->goal_.contains(this->start_) && this->accept({}, result)) {
      done = true;
      why = "goal reached";
    }
    while (!done) {
      if (const char* stop = this->stop_reason()) {
        why = stop;
        break;
      }
      this->progress_.report(this->elapsed(), this->stats_.iterations, this->states_.size(),
                             std::numeric_limits<double>::infinity(), best_distance_);
      ++this->stats_.iterations;
      const State alpha = this->alpha();
      double cost = 0.0;
      const int near = this->nearest_by_cost(alpha, cost);  // Figure 14.19, line 3, by rho* (L2376)
      if (!std::isfinite(cost)) continue;
      const State& xn = this->states_[static_cast<std::size_t>(near)];
      Path m = this->steering_.steer(xn, alpha);
      if (m.size == 0) continue;  // alpha is (to rounding) a vertex already
      if (m.duration() > this->options_.max_edge_duration) m = m.prefix(this->options_.max_edge_duration);
      auto check = this->check_edge(xn, m, true);
      State end = check.end;
      if (check.in_goal || !check.valid) {
        // Keep the prefix up to the goal, or part of the way to X_obs (L2358).
        const double keep = check.in_goal ? check.free_time : this->options_.obstacle_fraction * check.free_time;
        if (!(keep > 0.0)) continue;
        m = m.prefix(keep);
        // The prefix is simulated and checked again exactly as the plan will be re-simulated
        // (its last segment has other substeps than the cut one).
        check = this->check_edge(xn, m, false);
        if (!check.valid) continue;
        end = check.end;
      }
      const int v = add_vertex(end, near, m, cost_[static_cast<std::size_t>(near)] + m.duration());
      if (this->goal_.contains(end)) {
        if (this->accept(path_to(v), result)) {
          done = true;
          why = "goal reached";
        }
      }
    }
    if (!done && best_vertex_ > 0) this->approximate(path_to(best_vertex_), result, why);
    result.tree = this->export_tree([this](int v) { return parent_[static_cast<std::size_t>(v)]; },
                                    [this](int v) -> const Path& { return edge_[static_cast<std::size_t>(v)]; });
    this->finish(result, why, best_distance_);
    return result;
  }

private:
  int add_vertex(const State& x, int parent, const Path& edge, double cost) {
    const int id = this->nn_.add(x);
    this->states_.push_back(x);
    parent_.push_back(parent);
    edge_.push_back(edge);
    cost_.push_back(cost);
    const double d = this->goal_.distance(x);
    if (d < best_distance_) {
      best_distance_ = d;
      best_vertex_ = id;
    }
    return id;
  }

  std::vector<Path> path_to(int v) const {
    std::vector<Path> out;
    for (; v > 0; v = parent_[static_cast<std::size_t>(v)]) out.push_back(edge_[static_cast<std::size_t>(v)]);
    std::reverse(out.begin(), out.end());
    return out;
  }

  std::vector<int> parent_;
  std::vector<Path> edge_;
  std::vector<double> cost_;
  int best_vertex_ = 0;
  double best_distance_ = std::numeric_limits<double>::infinity();
};

/// rrt*-steer (see the file comment).
template <System S, class Checker, class Steering>
class RrtStarSteerRun : public SteerCommon<S, Checker, Steering> {
  using Base = SteerCommon<S, Checker, Steering>;
  using typename Base::Path;
  using typename Base::State;

public:
  using Base::Base;

  PlanResult<S> run() {
    PlanResult<S> result;
    add_vertex(this->start_, -1, Path{}, 0.0);
    std::string why;
    bool done = false;
    if (this->goal_.contains(this->start_) && this->accept({}, result)) {
      done = true;
      why = "goal reached";
    }
    const double eta = this->options_.max_edge_duration;
    while (!done) {
      if (const char* stop = this->stop_reason()) {
        why = stop;
        break;
      }
      this->progress_.report(this->elapsed(), this->stats_.iterations, this->states_.size(), result.cost,
                             best_distance_);
      ++this->stats_.iterations;
      const State alpha = this->alpha();
      double cost = 0.0;
      const int nearest = this->nearest_by_cost(alpha, cost);
      if (!std::isfinite(cost)) continue;
      const State& x_nearest = this->states_[static_cast<std::size_t>(nearest)];
      Path m = this->steering_.steer(x_nearest, alpha);
      if (m.size == 0) continue;
      bool cut = m.duration() > eta;
      State x_new = alpha;
      if (cut) {  // Steer(x_nearest, x_rand) within eta
        m = m.prefix(eta);
        x_new = this->end_state(x_nearest, m);
      }
      int parent = -1;
      Path edge;
      if (this->checker_.is_valid(x_new)) {
        // Near set: the 4 k nearest (topology), ranked by cost-to-come through them.
        const std::size_t n = this->states_.size();
        this->nn_.k_nearest(x_new, 4 * this->k_nearest_rule(n), this->neighbors_);
        near_.clear();
        bool has_nearest = false;
        for (const nn::Neighbor& nb : this->neighbors_) {
          const State& xv = this->states_[static_cast<std::size_t>(nb.id)];
          has_nearest = has_nearest || nb.id == nearest;
          near_.push_back({nb.id, cost_[static_cast<std::size_t>(nb.id)] + this->steering_.cost(xv, x_new)});
        }
        if (!has_nearest) near_.push_back({nearest, cost_[static_cast<std::size_t>(nearest)] + m.duration()});
        std::sort(near_.begin(), near_.end(), [](const Candidate& a, const Candidate& b) {
          return a.cost < b.cost || (a.cost == b.cost && a.id < b.id);
        });
        // Choose the parent: the first of least cost-to-come with a collision-free edge, among
        // the `parent_tries` cheapest (bounded work where most edges collide), or among all for
        // a state in X_G (a small goal region is reached from few of its neighbours).
        const int limit = this->goal_.contains(x_new) ? std::numeric_limits<int>::max() : parent_tries;
        int tries = 0;
        for (const Candidate& c : near_) {
          if (!std::isfinite(c.cost) || tries++ >= limit) break;
          const State& xp = this->states_[static_cast<std::size_t>(c.id)];
          Path e = c.id == nearest && !cut ? m : this->steering_.steer(xp, x_new);
          if (e.size == 0) continue;
          if (!this->check_edge(xp, e, false).valid) continue;
          parent = c.id;
          edge = e;
          break;
        }
      }
      if (parent < 0) {
        // No collision-free edge to x_new: as rrt-steer, part of the free prefix of the edge
        // from x_nearest (L2358) makes the new state, checked again as it will be simulated.
        auto reach = this->check_edge(x_nearest, m, false);
        if (!reach.valid) {
          const double keep = this->options_.obstacle_fraction * reach.free_time;
          if (!(keep > 0.0)) continue;
          m = m.prefix(keep);
          reach = this->check_edge(x_nearest, m, false);
          if (!reach.valid) continue;
          x_new = reach.end;
          // Its neighbours, for the rewiring below.
          this->nn_.k_nearest(x_new, 4 * this->k_nearest_rule(this->states_.size()), this->neighbors_);
          near_.clear();
          for (const nn::Neighbor& nb : this->neighbors_) near_.push_back({nb.id, 0.0});
        }  // else: x_nearest's edge was not among the candidates tried, and it is free
        parent = nearest;
        edge = m;
      }
      if (parent < 0) continue;
      const double new_cost = cost_[static_cast<std::size_t>(parent)] + edge.duration();
      const int v = add_vertex(x_new, parent, edge, new_cost);
      // Rewire the neighbours through x_new where that is cheaper.
      for (const Candidate& c : near_) {
        if (c.id == parent) continue;
        const State& xw = this->states_[static_cast<std::size_t>(c.id)];
        const double through = new_cost + this->steering_.cost(x_new, xw);
        if (!(through < cost_[static_cast<std::size_t>(c.id)] - 1e-12 * (1.0 + through))) continue;
        Path e = this->steering_.steer(x_new, xw);
        if (e.size == 0 || !this->check_edge(x_new, e, false).valid) continue;
        reparent(c.id, v, e, new_cost + e.duration());
      }
      improve(result);
      if (result.exact && this->options_.stop_at_first_solution) {
        done = true;
        why = "goal reached";
      }
    }
    if (!result.exact && best_vertex_ > 0) this->approximate(path_to(best_vertex_), result, why);
    result.tree = this->export_tree([this](int v) { return parent_[static_cast<std::size_t>(v)]; },
                                    [this](int v) -> const Path& { return edge_[static_cast<std::size_t>(v)]; });
    this->finish(result, why, best_distance_);
    return result;
  }

private:
  struct Candidate {
    int id;
    double cost;
  };
  // Parent candidates tried per sample, cheapest first.
  static constexpr int parent_tries = 16;

  int add_vertex(const State& x, int parent, const Path& edge, double cost) {
    const int id = this->nn_.add(x);
    this->states_.push_back(x);
    parent_.push_back(parent);
    edge_.push_back(edge);
    cost_.push_back(cost);
    children_.emplace_back();
    rejected_.push_back(false);
    if (parent >= 0) children_[static_cast<std::size_t>(parent)].push_back(id);
    if (this->goal_.contains(x)) goal_vertices_.push_back(id);
    const double d = this->goal_.distance(x);
    if (d < best_distance_) {
      best_distance_ = d;
      best_vertex_ = id;
    }
    return id;
  }

  // Makes `parent` the parent of w with edge e and cost `cost`, and lowers the costs of w's
  // subtree by the same amount.
  void reparent(int w, int parent, const Path& e, double cost) {
    auto& siblings = children_[static_cast<std::size_t>(parent_[static_cast<std::size_t>(w)])];
    siblings.erase(std::find(siblings.begin(), siblings.end(), w));
    parent_[static_cast<std::size_t>(w)] = parent;
    children_[static_cast<std::size_t>(parent)].push_back(w);
    edge_[static_cast<std::size_t>(w)] = e;
    const double delta = cost - cost_[static_cast<std::size_t>(w)];
    stack_.assign(1, w);
    while (!stack_.empty()) {
      const int u = stack_.back();
      stack_.pop_back();
      cost_[static_cast<std::size_t>(u)] += delta;
      for (const int c : children_[static_cast<std::size_t>(u)]) stack_.push_back(c);
    }
    cost_[static_cast<std::size_t>(w)] = cost;
  }

  // Verifies the goal vertex of least cost-to-come when it beats the best verified solution.
  void improve(PlanResult<S>& result) {
    while (true) {
      int best = -1;
      for (const int g : goal_vertices_)
        if (!rejected_[static_cast<std::size_t>(g)] &&
            (best < 0 || cost_[static_cast<std::size_t>(g)] < cost_[static_cast<std::size_t>(best)]))
          best = g;
      if (best < 0) return;
      const double c = cost_[static_cast<std::size_t>(best)];
      if (!(c < result.cost - 1e-9 * (1.0 + c))) return;
      if (this->accept(path_to(best), result)) return;
      rejected_[static_cast<std::size_t>(best)] = true;  // the re-check failed: never again
    }
  }

  std::vector<Path> path_to(int v) const {
    std::vector<Path> out;
    for (; v > 0; v = parent_[static_cast<std::size_t>(v)]) out.push_back(edge_[static_cast<std::size_t>(v)]);
    std::reverse(out.begin(), out.end());
    return out;
  }

  std::vector<int> parent_;
  std::vector<Path> edge_;
  std::vector<double> cost_;
  std::vector<std::vector<int>> children_;
  std::vector<bool> rejected_;
  std::vector<int> goal_vertices_;
  std::vector<Candidate> near_;
  std::vector<int> stack_;
  int best_vertex_ = 0;
  double best_distance_ = std::numeric_limits<double>::infinity();
};

/// prm-steer (see the file comment).
template <System S, class Checker, class Steering>
class PrmSteerRun : public SteerCommon<S, Checker, Steering> {
  using Base = SteerCommon<S, Checker, Steering>;
  using typename Base::Path;
  using typename Base::State;

public:
  using Base::Base;

  PlanResult<S> run() {
    PlanResult<S> result;
    add_node(this->start_);
    std::string why;
    bool done = false;
    if (this->goal_.contains(this->start_) && this->accept({}, result)) {
      done = true;
      why = "goal reached";
    }
    while (!done) {
      if (const char* stop = this->stop_reason()) {
        why = stop;
        break;
      }
      this->progress_.report(this->elapsed(), this->stats_.iterations, this->states_.size(),
                             std::numeric_limits<double>::infinity(), best_distance_);
      ++this->stats_.iterations;
      const State x = this->alpha();
      ++this->stats_.collision_checks;
      if (!this->checker_.is_valid(x)) continue;
      // Neighbours first (the new node is not in the k-d tree yet).
      this->nn_.k_nearest(x, this->k_nearest_rule(this->states_.size()), this->neighbors_);
      const int v = add_node(x);
      bool grew = false;
      for (const nn::Neighbor& nb : this->neighbors_) grew = connect(v, nb.id) | grew;
      if (!grew) continue;
      const int root = find(0);
      // A new path can only exist when the new edges touch x_I's component and it holds a goal node.
      if (find(v) != root || !has_goal_[static_cast<std::size_t>(root)]) continue;
      // x_I and a goal node are (weakly) connected: the shortest path, if the directed graph has one.
      const int target = dijkstra();
      if (target < 0) continue;
      if (this->accept(path_to(target), result)) {
        done = true;
        why = "goal reached";
      } else {
        is_goal_[static_cast<std::size_t>(target)] = false;  // refused by the re-check: not a goal node again
      }
    }
    // The shortest-path tree from x_I as the exported tree (nodes it does not reach: parent -1).
    dijkstra();
    result.tree = this->export_tree([this](int v) { return v == 0 ? -1 : previous_[static_cast<std::size_t>(v)]; },
                                    [this](int v) -> const Path& {
                                      scratch_ = edge_path(previous_edge_[static_cast<std::size_t>(v)],
                                                           previous_[static_cast<std::size_t>(v)]);
                                      return scratch_;
                                    });
    this->stats_.nodes = this->states_.size();
    this->finish(result, why, best_distance_);
    return result;
  }

  std::uint64_t edge_count() const { return edges_; }

private:
  struct Edge {
    int to;
    double cost;
    bool reversed;  // the path is steering_.reversed(steer(to, from))
  };

  int add_node(const State& x) {
    const int id = this->nn_.add(x);
    this->states_.push_back(x);
    out_.emplace_back();
    union_parent_.push_back(id);
    const bool goal = this->goal_.contains(x);
    is_goal_.push_back(goal);
    has_goal_.push_back(goal);
    best_distance_ = std::min(best_distance_, this->goal_.distance(x));
    return id;
  }

  // Tries the edges a -> b and b -> a; returns whether one was added.
  bool connect(int a, int b) {
    const State& xa = this->states_[static_cast<std::size_t>(a)];
    const State& xb = this->states_[static_cast<std::size_t>(b)];
    bool added = false;
    auto try_edge = [&](int from, int to, const State& x0, const State& x1) {
      if (this->steering_.cost(x0, x1) > this->options_.max_edge_duration) return false;
      const Path m = this->steering_.steer(x0, x1);
      if (m.size == 0 || !this->check_edge(x0, m, false).valid) return false;
      const double c = m.duration();
      out_[static_cast<std::size_t>(from)].push_back({to, c, false});
      if (this->steering_.symmetric()) out_[static_cast<std::size_t>(to)].push_back({from, c, true});
      edges_ += this->steering_.symmetric() ? 2 : 1;
      return true;
    };
    added = try_edge(a, b, xa, xb);
    if (!this->steering_.symmetric()) added = try_edge(b, a, xb, xa) || added;
    if (added) unite(a, b);
    return added;
  }

  Path edge_path(const Edge& e, int from) const {
    const State& x0 = this->states_[static_cast<std::size_t>(from)];
    const State& x1 = this->states_[static_cast<std::size_t>(e.to)];
    return e.reversed ? this->steering_.reversed(this->steering_.steer(x1, x0)) : this->steering_.steer(x0, x1);
  }

  int find(int v) {
    while (union_parent_[static_cast<std::size_t>(v)] != v) {
      union_parent_[static_cast<std::size_t>(v)] =
          union_parent_[static_cast<std::size_t>(union_parent_[static_cast<std::size_t>(v)])];
      v = union_parent_[static_cast<std::size_t>(v)];
    }
    return v;
  }
  void unite(int a, int b) {
    a = find(a);
    b = find(b);
    if (a == b) return;
    if (b < a) std::swap(a, b);  // the smaller id stays the root (deterministic)
    union_parent_[static_cast<std::size_t>(b)] = a;
    if (has_goal_[static_cast<std::size_t>(b)]) has_goal_[static_cast<std::size_t>(a)] = true;
  }

  // Dijkstra from x_I over the directed roadmap; returns the goal node of least cost (-1: none
  // reachable). Fills previous_ and previous_edge_.
  int dijkstra() {
    const std::size_t n = this->states_.size();
    distance_.assign(n, std::numeric_limits<double>::infinity());
    previous_.assign(n, -1);
    previous_edge_.assign(n, Edge{-1, 0.0, false});
    heap_.clear();
    distance_[0] = 0.0;
    heap_.push_back({0.0, 0});
    const auto later = [](const std::pair<double, int>& a, const std::pair<double, int>& b) {
      return a.first > b.first || (a.first == b.first && a.second > b.second);
    };
    int found = -1;
    while (!heap_.empty()) {
      std::pop_heap(heap_.begin(), heap_.end(), later);
      const auto [d, u] = heap_.back();
      heap_.pop_back();
      if (d > distance_[static_cast<std::size_t>(u)]) continue;
      if (found < 0 && is_goal_[static_cast<std::size_t>(u)]) found = u;  // keep going: fill the tree
      for (const Edge& e : out_[static_cast<std::size_t>(u)]) {
        const double nd = d + e.cost;
        if (nd < distance_[static_cast<std::size_t>(e.to)]) {
          distance_[static_cast<std::size_t>(e.to)] = nd;
          previous_[static_cast<std::size_t>(e.to)] = u;
          previous_edge_[static_cast<std::size_t>(e.to)] = e;
          heap_.push_back({nd, e.to});
          std::push_heap(heap_.begin(), heap_.end(), later);
        }
      }
    }
    return found;
  }

  std::vector<Path> path_to(int v) const {
    std::vector<Path> out;
    for (; v > 0; v = previous_[static_cast<std::size_t>(v)])
      out.push_back(edge_path(previous_edge_[static_cast<std::size_t>(v)], previous_[static_cast<std::size_t>(v)]));
    std::reverse(out.begin(), out.end());
    return out;
  }

  std::vector<std::vector<Edge>> out_;
  std::vector<int> union_parent_;
  std::vector<bool> is_goal_, has_goal_;
  std::vector<double> distance_;
  std::vector<int> previous_;
  std::vector<Edge> previous_edge_;
  std::vector<std::pair<double, int>> heap_;
  Path scratch_;
  std::uint64_t edges_ = 0;
  double best_distance_ = std::numeric_limits<double>::infinity();
};

template <template <class, class, class> class Run, System S, class Checker>
PlanResult<S> run_steering_planner(const char* where, const S& sys, const Checker& checker,
                                   const typename S::State& start, const Goal& goal,
                                   const collision::StateBounds& sample_bounds, const PlannerOptions& options) {
  if constexpr (has_steering_v<S>) {
    const typename S::State x0 = detail::checked_start(sys, checker, start, goal, options, where);  // verify.hpp
    Run<S, Checker, typename SteeringFor<S>::type> run(where, sys, checker, x0, goal, sample_bounds, options);
    return run.run();
  } else {
    no_steering<S>(where);
  }
}

}  // namespace detail

/// "rrt-steer": the RRT with exact steering (see the file comment). Arguments and exceptions as
/// rdt(); also throws kinoplan::invalid_argument when S has no steering function.
template <System S, class Checker>
  requires PlanningChecker<Checker, S>
PlanResult<S> rrt_steer(const S& sys, const Checker& checker, const typename S::State& start, const Goal& goal,
                        const collision::StateBounds& sample_bounds, const PlannerOptions& options = {}) {
  return detail::run_steering_planner<detail::RrtSteerRun>("rrt-steer", sys, checker, start, goal, sample_bounds,
                                                           options);
}

/// "prm-steer": the roadmap with exact steering (see the file comment).
template <System S, class Checker>
  requires PlanningChecker<Checker, S>
PlanResult<S> prm_steer(const S& sys, const Checker& checker, const typename S::State& start, const Goal& goal,
                        const collision::StateBounds& sample_bounds, const PlannerOptions& options = {}) {
  return detail::run_steering_planner<detail::PrmSteerRun>("prm-steer", sys, checker, start, goal, sample_bounds,
                                                           options);
}

/// "rrt*-steer": RRT* with exact steering, anytime (see the file comment).
template <System S, class Checker>
  requires PlanningChecker<Checker, S>
PlanResult<S> rrt_star_steer(const S& sys, const Checker& checker, const typename S::State& start, const Goal& goal,
                             const collision::StateBounds& sample_bounds, const PlannerOptions& options = {}) {
  return detail::run_steering_planner<detail::RrtStarSteerRun>("rrt*-steer", sys, checker, start, goal,
                                                               sample_bounds, options);
}

}  // namespace kinoplan::planners
