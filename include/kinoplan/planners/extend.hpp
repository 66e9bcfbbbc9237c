#pragma once
/// \file extend.hpp
/// One tree of the RDT family with its local planning method (Section 14.4.3; Figure 14.19,
/// lines 3-6): the search tree with its swath (tree.hpp), the fixed candidate controls (U_d, or a
/// grid of U) with the rule that a candidate is never applied twice from the same point, random
/// controls, and the insertion of the best candidate's violation-free prefix with edge splitting
/// (Figure 14.20). The unidirectional RDT (rdt.hpp), the bidirectional RDT (birdt.hpp) and the
/// resolution-complete RDT (rdt-rc, birdt.hpp) grow their trees with it; the backward tree of the
/// bidirectional RDT is a TreeExtender over ReversedSystem<S> (14.20): its edges are integrated
/// in reverse time, so that applying the edge's action forward from the child leads to the parent.
///
/// The extender owns no random generator: it draws from the planner's one (determinism), and it
/// counts into the planner's PlannerStats.

#include <Eigen/Core>
#include <algorithm>
#include <bit>
#include <cmath>
#include <concepts>
#include <cstdint>
#include <limits>
#include <string_view>
#include <utility>
#include <vector>

#include "kinoplan/collision/segment.hpp"
#include "kinoplan/core/concepts.hpp"
#include "kinoplan/core/sampler.hpp"
#include "kinoplan/core/topology.hpp"
#include "kinoplan/planners/common.hpp"
#include "kinoplan/planners/metric.hpp"
#include "kinoplan/planners/tree.hpp"
#include "kinoplan/sim/integrators.hpp"

namespace kinoplan::planners::detail {

/// The grid of a box U with `levels` values per unrestricted coordinate (lower to upper, evenly
/// spaced; levels >= 2), and each restricted coordinate's allowed values; U_d itself when U is
/// finite. Throws (naming `where`) for an unbounded coordinate or more than 100000 elements.
template <class Action, class Set>
std::vector<Action> control_grid(const Set& set, int levels, std::string_view where) {
  if (set.is_finite()) return std::vector<Action>(set.discrete().begin(), set.discrete().end());
  const int m = set.dim();
  std::vector<std::vector<double>> axis(static_cast<std::size_t>(m));
  for (int i = 0; i < m; ++i) {
    std::vector<double>& a = axis[static_cast<std::size_t>(i)];
    if (!set.values(i).empty()) {
      a = set.values(i);
      continue;
    }
    const double lo = set.lower()(i), hi = set.upper()(i);
    if (!std::isfinite(lo) || !std::isfinite(hi))
      check::fail(where, "the action set has no U_d and coordinate " + std::to_string(i) +
                             " of its box is unbounded; a grid of controls needs finite bounds");
    if (!(hi > lo)) {
      a.push_back(lo);
      continue;
    }
    for (int k = 0; k < levels; ++k) a.push_back(k + 1 == levels ? hi : lo + (hi - lo) * k / (levels - 1));
  }
  std::size_t total = 1;
  for (const auto& a : axis) {
    total *= a.size();
    if (total > 100000) check::fail(where, "the grid of controls has more than 100000 elements; give U_d");
  }
  std::vector<Action> out;
  out.reserve(total);
  std::vector<std::size_t> digit(static_cast<std::size_t>(m), 0);
  for (std::size_t n = 0; n < total; ++n) {
    Action u = zero_vector<Action>(m);
    for (int i = 0; i < m; ++i) u(i) = axis[static_cast<std::size_t>(i)][digit[static_cast<std::size_t>(i)]];
    out.push_back(u);
    for (int i = 0; i < m; ++i) {  // odometer increment
      if (++digit[static_cast<std::size_t>(i)] < axis[static_cast<std::size_t>(i)].size()) break;
      digit[static_cast<std::size_t>(i)] = 0;
    }
  }
  return out;
}

/// The fixed candidate controls of the best-control LPM: U_d when the action set has one, else
/// the grid {lower, middle, upper} of each coordinate of the box (the allowed values of a
/// restricted coordinate instead).
template <class Action, class Set>
std::vector<Action> candidate_controls(const Set& set, std::string_view where) {
  // (The set's Action may differ from the system's in its storage bound: copy element-wise.)
  if (!set.discrete().empty()) return std::vector<Action>(set.discrete().begin(), set.discrete().end());
  return control_grid<Action>(set, 3, where);
}

/// A uniformly random element of U: of U_d when U is finite, else uniform in the box with each
/// restricted coordinate drawn among its allowed values. Requires finite bounds (checked by
/// the planner before: require_random_controls in verify.hpp).
template <class Action, class Set, class Uniform>
Action random_control(const Set& set, Uniform&& uniform) {
  const auto pick = [&](std::size_t n) {
    return std::min(n - 1, static_cast<std::size_t>(uniform() * static_cast<double>(n)));
  };
  if (set.is_finite()) return Action(set.discrete()[pick(set.discrete().size())]);
  Action u = zero_vector<Action>(set.dim());
  for (int i = 0; i < set.dim(); ++i) {
    const auto& values = set.values(i);
    if (!values.empty()) {
      u(i) = values[pick(values.size())];
    } else {
      const double lo = set.lower()(i), hi = set.upper()(i);
      u(i) = std::min(hi, lo + uniform() * (hi - lo));
    }
  }
  return u;
}

/// The longest valid prefix of path[0..n]: the largest k such that every segment up to path[k] is
/// valid (segment_valid), by the checker's own valid_prefix when it has one (a chain of segments
/// checked with shared clearances); 0 or -1 when the first segment or path[0] is invalid.
template <class Checker, class State>
int valid_prefix(const Checker& checker, const State* path, int n) {
  if constexpr (requires { { checker.valid_prefix(path, n) } -> std::convertible_to<int>; }) {
    return checker.valid_prefix(path, n);
  } else {
    for (int k = 1; k <= n; ++k)
      if (!checker.segment_valid(path[k - 1], path[k])) return k - 1;
    return n;
  }
}

/// The swath resolution of a tree of `sys` with primitives of `steps` steps: options.swath_stride,
/// or when 0: every step if the primitives will be refined (`refine`: rrt-rc's shorter models),
/// half the primitive's length if the system gives U_d, else the primitive's length
/// (PlannerOptions::swath_stride).
template <class S>
int swath_stride(const S& sys, const PlannerOptions& options, int steps, bool refine) {
  if (options.swath_stride > 0) return options.swath_stride;
  if (refine) return 1;
  return sys.action_set().discrete().empty() ? std::max(1, steps) : std::max(1, steps / 2);
}

/// A tree grown by the LPM of Section 14.4.3 (see the file comment). S may be a ReversedSystem.
template <System S, class Checker, class State = typename S::State>
class TreeExtender {
public:
  using Action = typename S::Action;

  /// What one extension did: the vertex it added (-1: every candidate failed) and whether its
  /// edge was cut at a state satisfying the caller's `stop` predicate; the new points are the ids
  /// [first_point, end_point).
  struct Extension {
    int vertex = -1;
    bool stopped = false;
    int first_point = 0;
    int end_point = 0;
  };

  /// A tree holding only `root`, with the discrete-time model 0: the fixed candidate controls
  /// `fixed` (may be empty when only random controls are used) and primitives of `steps` steps
  /// of options.step. `metric` is rho(tree point, target) for the nearest point and the LPM;
  /// `swath_stride` the resolution of the indexed swath (tree.hpp).
  TreeExtender(const S& sys, const Checker& checker, const State& root, const PlannerOptions& options,
               RandomSampler<State>& random, PlannerStats& stats, RdtMetric<State> metric, std::vector<Action> fixed,
               int steps, int per_extension, int swath_stride)
      : sys_(sys), checker_(checker), options_(options), random_(random), stats_(stats), topology_(metric_topology(sys.topology(), options)),
        metric_(std::move(metric)),
        tree_(topology_, root, zero_vector<Action>(sys.action_dim()), options.step, swath_stride) {
    add_model(std::move(fixed), steps, per_extension);
  }

  /// Adds a discrete-time model (candidate controls U_d and primitive length Delta t = steps h;
  /// at most `per_extension` of the untried candidates are applied per extension) and returns its
  /// index; the tree keeps using the current one until use_model.
  int add_model(std::vector<Action> fixed, int steps, int per_extension) {
    Model model;
    model.words = (fixed.size() + 63) / 64;
    model.fixed = std::move(fixed);
    model.steps = steps;
    model.per_extension = static_cast<std::size_t>(std::max(1, per_extension));
    models_.push_back(std::move(model));
    const Model& m = models_.back();
    const std::size_t slots = options_.local_planner == LocalPlanner::best_control
                                  ? std::min(m.fixed.size(), m.per_extension) +
                                        static_cast<std::size_t>(options_.random_controls)
                                  : 1;
    slots_ = std::max({slots_, slots, std::size_t{1}});
    max_steps_ = std::max(max_steps_, steps);
    untried_.resize(std::max(untried_.size(), m.fixed.size()));
    candidates_.resize(slots_);
    order_.resize(slots_);
    buffer_.resize(slots_ * static_cast<std::size_t>(max_steps_ + 1), zero_vector<State>(sys_.state_dim()));
    if (models_.size() == 1) use_model(0);
    return static_cast<int>(models_.size()) - 1;
  }

  /// Switches to model k (the zig-zag of Figure 14.7 in rdt-rc). Each model remembers which of
  /// its candidates every point has tried ("never the same primitive twice", Section 14.4.3), and a
  /// point is active exactly when it has something left to try in the current model.
  void use_model(int k) {
    current_ = k;
    Model& m = models_[static_cast<std::size_t>(k)];
    const int points = tree_.point_count();
    m.tried.resize(static_cast<std::size_t>(points) * m.words, 0);
    // Points added while another model was in use: an intermediate point must not retrace its
    // own edge, i.e. apply the edge's action again if it is among this model's candidates.
    for (int id = m.known_points; id < points; ++id) {
      if (tree_.vertex_of(id) >= 0) continue;
      const Action& along = tree_.vertex(tree_.ref(id).vertex).action;
      for (std::size_t j = 0; j < m.fixed.size(); ++j)
        if (m.fixed[j] == along) mark_tried(id, static_cast<int>(j));
    }
    m.known_points = points;
    if (models_.size() > 1)
      for (int id = 0; id < points; ++id) {
        if (!tree_.is_indexed(id)) continue;  // never a NEAREST answer (swath_stride)
        const bool active = !exhausted(id);
        if (active != tree_.is_active(id)) active ? tree_.activate(id) : tree_.deactivate(id);
      }
  }

  int model() const { return current_; }
  int model_count() const { return static_cast<int>(models_.size()); }
  SearchTree<State, Action>& tree() { return tree_; }
  const SearchTree<State, Action>& tree() const { return tree_; }
  int steps() const { return model_ref().steps; }
  /// The active point of the swath nearest to x under the tree's metric, or id -1 (Figure 14.19, line 3).
  nn::Neighbor nearest(const State& x) const { return tree_.nearest(x, metric_); }
  std::size_t candidate_count() const { return model_ref().fixed.size(); }

  /// The LPM from point `pid` toward `alpha` and the insertion of the best candidate's
  /// violation-free prefix (cut at the first state for which stop(x) holds). A point with nothing
  /// left to try is deactivated. `clip`: clip the candidates at the state nearest alpha when
  /// options.clip_at_sample is set (the RDT passes false toward a goal sample: see
  /// PlannerOptions::clip_at_sample).
  template <class Stop>
  Extension extend(int pid, const State& alpha, Stop&& stop, bool clip = true) {
    const Model& m = model_ref();
    const std::vector<Action>& fixed = m.fixed;
    const int steps = m.steps;
    Extension out;
    out.first_point = out.end_point = tree_.point_count();
    const State xn = tree_.point(pid);
    std::size_t count = 0;
    auto uniform = [this] { return random_.uniform(); };
    if (options_.local_planner == LocalPlanner::best_control) {
      const std::uint64_t* marks = marks_of(pid);
      const std::size_t untried = untried_count(pid);
      const std::size_t take = std::min(untried, m.per_extension);
      if (take < untried && 2 * untried >= fixed.size()) {
        // More than the model allows per extension, and at least half of U_d untried (a grid of
        // a continuous U: 3^m candidates, a handful per extension): a uniformly random subset
        // by rejection, about two draws per pick, instead of listing every untried candidate.
        const auto n = static_cast<double>(fixed.size());
        for (std::size_t i = 0; i < take; ++i) {
          int j;
          do {
            j = static_cast<int>(std::min(fixed.size() - 1, static_cast<std::size_t>(random_.uniform() * n)));
          } while (tried(pid, j) || std::find(untried_.begin(), untried_.begin() + static_cast<std::ptrdiff_t>(i), j) !=
                                        untried_.begin() + static_cast<std::ptrdiff_t>(i));
          untried_[i] = j;
        }
      } else {
        // The untried candidates in order, word by word; more than the model allows per
        // extension: a uniformly random subset (partial Fisher-Yates shuffle).
        std::size_t listed = 0;
        for (std::size_t w = 0; w < m.words; ++w)
          for (std::uint64_t open = ~marks[w]; open != 0; open &= open - 1) {
            const std::size_t j = 64 * w + static_cast<std::size_t>(std::countr_zero(open));
            if (j >= fixed.size()) break;
            untried_[listed++] = static_cast<int>(j);
          }
        if (take < untried)
          for (std::size_t i = 0; i < take; ++i) {
            const std::size_t left = untried - i;
            const auto offset = static_cast<std::size_t>(random_.uniform() * static_cast<double>(left));
            const std::size_t j = i + std::min(left - 1, offset);
            std::swap(untried_[i], untried_[j]);
          }
      }
      for (std::size_t i = 0; i < take; ++i)
        candidates_[count++] = {fixed[static_cast<std::size_t>(untried_[i])], untried_[i], 0, 0.0};
      for (int r = 0; r < options_.random_controls; ++r)
        candidates_[count++] = {random_control<Action>(sys_.action_set(), uniform), -1, 0, 0.0};
    } else {
      candidates_[count++] = {random_control<Action>(sys_.action_set(), uniform), -1, 0, 0.0};
    }
    if (count == 0) {
      tree_.deactivate(pid);
      return out;
    }
    // Apply each candidate for Delta t (no collision checking yet) and score it by rho to alpha
    // (the tree's metric).
    RK4 integrator;
    const double duration = steps * options_.step;
    for (std::size_t c = 0; c < count; ++c) {
      State* path = &buffer_[c * static_cast<std::size_t>(steps + 1)];
      path[0] = xn;
      integrator.integrate(sys_, xn, candidates_[c].action, duration, steps,
                           [path](int k, const State& xk) { path[k] = xk; });
      stats_.propagations += static_cast<std::uint64_t>(steps);
      Candidate& cand = candidates_[c];
      if (clip && options_.clip_at_sample) {
        // Clipped at the indexed state nearest alpha (multiples of the swath stride: an edge cut
        // elsewhere would end at a point NEAREST never returns; a stride of at least the
        // primitive's length leaves it whole); with a curve metric "nearest" along the primitive
        // is judged by the topology metric (the curve costs a few microseconds per state) and the
        // clipped state is scored by the curve.
        cand.score = std::numeric_limits<double>::infinity();
        const int stride = tree_.swath_stride();
        for (int k = std::min(stride, steps); k <= steps; k += stride) {
          const double d = topology_.distance(path[k], alpha);
          if (d < cand.score) {
            cand.score = d;
            cand.steps = k;
          }
        }
        if (metric_.curve()) cand.score = metric_(path[cand.steps], alpha);
      } else {
        cand.score = metric_(path[steps], alpha);
        cand.steps = steps;
      }
      order_[c] = c;
    }
    // Best first; ties keep the candidate order (deterministic). Insertion sort: a handful of
    // candidates, and std::stable_sort may allocate.
    for (std::size_t i = 1; i < count; ++i)
      for (std::size_t j = i; j > 0 && candidates_[order_[j - 1]].score > candidates_[order_[j]].score; --j)
        std::swap(order_[j - 1], order_[j]);
    for (std::size_t o = 0; o < count; ++o) {
      const Candidate& cand = candidates_[order_[o]];
      const State* path = &buffer_[order_[o] * static_cast<std::size_t>(steps + 1)];
      if (cand.control >= 0) mark_tried(pid, cand.control);
      // Violation-free prefix, cut at the first state where `stop` holds.
      const int valid = valid_prefix(checker_, path, cand.steps);
      stats_.collision_checks += static_cast<std::uint64_t>(std::min(std::max(valid, 0) + 1, cand.steps));
      int free = 0;
      bool stopped = false;
      for (int k = 1; k <= valid; ++k) {
        free = k;
        if (stop(path[k])) {
          stopped = true;
          break;
        }
      }
      if (free == 0) continue;  // the first step already collides: try the next candidate
      int kept = free;
      if (!stopped && free < cand.steps)  // ran into X_obs: keep only part of the way (L2358)
        kept = std::max(1, static_cast<int>(std::floor(options_.obstacle_fraction * free)));
      const int parent = tree_.make_vertex(pid);  // splits the edge through x_n (Figure 14.20)
      const int v = tree_.add_edge(parent, cand.action, cand.control, path, kept);
      // Tried-marks of the new points: an intermediate point must not retrace its own edge.
      models_[static_cast<std::size_t>(current_)].tried.resize(static_cast<std::size_t>(tree_.point_count()) * m.words, 0);
      models_[static_cast<std::size_t>(current_)].known_points = tree_.point_count();
      for (int id = out.first_point; id < tree_.point_count(); ++id)
        if (cand.control >= 0 && tree_.vertex_of(id) < 0) mark_tried(id, cand.control);
      out.vertex = v;
      out.stopped = stopped;
      out.end_point = tree_.point_count();
      break;
    }
    if (exhausted(pid)) tree_.deactivate(pid);
    return out;
  }

private:
  struct Candidate {
    Action action;
    int control;  // index into fixed_, -1 for a random control
    int steps;    // steps to keep (clipped)
    double score;
  };

  // A discrete-time model: U_d, Delta t, and the tried-marks of its candidates (words per point).
  struct Model {
    std::vector<Action> fixed;
    int steps = 1;
    std::size_t per_extension = 1;
    std::size_t words = 0;
    std::vector<std::uint64_t> tried;
    int known_points = 0;  // points whose marks are up to date
  };

  const Model& model_ref() const { return models_[static_cast<std::size_t>(current_)]; }
  // The tried-marks of `point` in the current model: m.words words, bit j for candidate j.
  // (data() + offset: a model without fixed candidates has no words, and its vector may be empty.)
  const std::uint64_t* marks_of(int point) const {
    const Model& m = model_ref();
    return m.tried.data() + static_cast<std::size_t>(point) * m.words;
  }
  bool tried(int point, int control) const {
    return (marks_of(point)[static_cast<std::size_t>(control) / 64] >> (static_cast<unsigned>(control) % 64)) & 1u;
  }
  void mark_tried(int point, int control) {
    Model& m = models_[static_cast<std::size_t>(current_)];
    m.tried[static_cast<std::size_t>(point) * m.words + static_cast<std::size_t>(control) / 64] |=
        std::uint64_t{1} << (static_cast<unsigned>(control) % 64);
  }
  bool exhausted(int point) const {
    if (options_.local_planner != LocalPlanner::best_control || options_.random_controls > 0) return false;
    return untried_count(point) == 0;
  }
  // The candidates of the current model that `point` has not tried (tried-marks beyond U_d are
  // never set).
  std::size_t untried_count(int point) const {
    const Model& m = model_ref();
    const std::uint64_t* marks = marks_of(point);
    std::size_t count = m.fixed.size();
    for (std::size_t w = 0; w < m.words; ++w) count -= static_cast<std::size_t>(std::popcount(marks[w]));
    return count;
  }

  const S& sys_;
  const Checker& checker_;
  const PlannerOptions& options_;
  RandomSampler<State>& random_;
  PlannerStats& stats_;
  Topology topology_;
  RdtMetric<State> metric_;
  SearchTree<State, Action> tree_;
  std::vector<Model> models_;
  int current_ = 0;
  std::size_t slots_ = 0;  // candidates per extension, the largest over the models
  int max_steps_ = 1;
  std::vector<Candidate> candidates_;
  std::vector<std::size_t> order_;
  std::vector<int> untried_;   // scratch: indices of the untried fixed candidates
  std::vector<State> buffer_;  // (max_steps + 1) states per candidate
};

}  // namespace kinoplan::planners::detail
