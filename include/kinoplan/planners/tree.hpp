#pragma once
/// \file tree.hpp
/// The search graph of the general framework of Section 14.3.4, as a tree grown forward from x_I,
/// with its swath S(G): every edge is a motion primitive "apply u for `steps` integration steps of
/// length h", and the states at the step boundaries inside an edge are stored as intermediate
/// points (the approximate swath of Section 14.4.3, "Efficiently finding nearest points"; Figure
/// 5.22). Vertices and intermediate points are indexed together in one nearest-neighbour
/// structure (nn::KdTree under the topology metric), so NEAREST(S(G), alpha) of Figure 14.19 is
/// one query. The swath's resolution is `swath_stride`: the root and, along each edge as it is
/// inserted, the states at multiples of the stride steps from its start are indexed (1: every
/// state; the primitive's length: the ends of whole primitives, the reachability tree of the
/// discrete-time model, Section 14.2.2); the other states (inside edges, and the ends of edges
/// cut short by an obstacle, the goal or clipping at the sample) are stored, for splitting,
/// plans and plotting, but never returned by NEAREST.
///
/// Edge splitting (Figure 14.20; Section 14.3.4 step 4): when a point inside an edge is chosen for
/// expansion, the edge (p -> c, u, n steps) becomes two edges with the same action, (p -> m, u, k)
/// and (m -> c, u, n - k), and the point becomes the vertex m. Because every edge is integrated
/// with the fixed step h from its start, the states of the first k steps of the old edge are
/// exactly those of the new edge p -> m, and its remaining states are those of m -> c integrated
/// from m: splitting changes no state (up to the rounding of re-simulation with step (k h) / k).
///
/// Point ids are stable; a point that becomes a vertex by a split keeps its id. Allocation happens
/// per inserted edge, never per query.

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "kinoplan/core/errors.hpp"
#include "kinoplan/core/topology.hpp"
#include "kinoplan/nn/kdtree.hpp"
#include "kinoplan/planners/common.hpp"

namespace kinoplan::planners {

/// A forward search tree with its swath. `State` and `Action` are Eigen column vectors.
template <class State, class Action>
class SearchTree {
public:
  /// Where a point of the swath lies: on the edge into vertex `vertex`, `step` integration steps
  /// after the edge's start. step == vertex's edge steps means the point is the vertex itself (the
  /// root has 0 steps); 0 < step < steps means it is an intermediate point.
  struct PointRef {
    int vertex;
    int step;
  };

  /// A vertex and the edge from its parent.
  struct Vertex {
    int point = -1;         ///< its point id
    int parent = -1;        ///< parent vertex (-1 for the root)
    Action action;          ///< the action held along the edge from the parent
    int control = -1;       ///< index of the action among the planner's fixed candidates, -1 if none
    int steps = 0;          ///< the edge lasts steps * h
    double cost = 0.0;      ///< cost-to-come: time from x_I, sum of the edge durations
    std::vector<int> swath; ///< point ids of the edge's intermediate states, steps 1 .. steps - 1
  };

  /// A tree holding only the root x0. `h` is the integration step (edge durations are steps * h);
  /// `swath_stride` >= 1 the resolution of the indexed swath (see the file comment).
  SearchTree(const Topology& topology, const State& x0, const Action& zero_action, double h, int swath_stride = 1)
      : kd_(topology), h_(h), stride_(swath_stride) {
    check::positive(h, "SearchTree", "h");
    if (swath_stride < 1)
      check::fail("SearchTree", "swath_stride must be positive, got " + std::to_string(swath_stride));
    Vertex root;
    root.action = zero_action;
    root.point = add_point(x0, 0, 0);
    vertices_.push_back(std::move(root));
  }

  int vertex_count() const { return static_cast<int>(vertices_.size()); }
  int point_count() const { return static_cast<int>(points_.size()); }
  const Vertex& vertex(int v) const { return vertices_[static_cast<std::size_t>(v)]; }
  const State& point(int id) const { return points_[static_cast<std::size_t>(id)]; }
  const PointRef& ref(int id) const { return refs_[static_cast<std::size_t>(id)]; }
  const State& state(int v) const { return point(vertex(v).point); }
  double step() const { return h_; }
  /// The vertex a point is, or -1 when it lies inside an edge.
  int vertex_of(int id) const {
    const PointRef& r = ref(id);
    return r.step == vertex(r.vertex).steps ? r.vertex : -1;
  }

  /// The nearest indexed point of the swath to x (active points only).
  nn::Neighbor nearest(const State& x) const { return to_point(kd_.nearest(x)); }
  /// The point of the swath nearest to x under a metric that dominates the topology metric
  /// (planners/metric.hpp; KdTree::nearest_dominating).
  template <class Metric>
  nn::Neighbor nearest(const State& x, const Metric& metric) const {
    if (!metric.curve()) return nearest(x);
    if (const int k = metric.candidates(); k > 0) {
      // Approximate: the best under the metric of the k nearest under the topology metric.
      kd_.k_nearest(x, k, scratch_);
      nn::Neighbor best;
      for (const nn::Neighbor& n : scratch_) {
        const int id = indexed_[static_cast<std::size_t>(n.id)];
        const nn::Neighbor c{id, metric.bounded(point(id), x, best.distance)};
        if (nn::closer(c, best)) best = c;
      }
      return best;
    }
    return to_point(kd_.nearest_dominating(x, metric.dominance(), [&](int k, double best) {
      return metric.bounded(point(indexed_[static_cast<std::size_t>(k)]), x, best);
    }));
  }
  /// Removes a point from nearest-neighbour answers (it has nothing left to try).
  void deactivate(int id) {
    if (const int k = key_of(id); k >= 0) kd_.deactivate(k);
  }
  /// Returns a deactivated point to the nearest-neighbour answers (new candidates to try).
  void activate(int id) {
    if (const int k = key_of(id); k >= 0) kd_.activate(k);
  }
  /// True when the point is indexed and active (NEAREST may return it).
  bool is_active(int id) const {
    const int k = key_of(id);
    return k >= 0 && kd_.is_active(k);
  }
  /// True when the point is in the nearest-neighbour structure (see swath_stride).
  bool is_indexed(int id) const { return key_of(id) >= 0; }
  int swath_stride() const { return stride_; }

  /// Makes point `id` a vertex, splitting its edge there if it lies inside one (Figure 14.20),
  /// and returns the vertex.
  int make_vertex(int id) {
    const PointRef r = ref(id);
    Vertex& c = vertices_[static_cast<std::size_t>(r.vertex)];
    if (r.step == c.steps) return r.vertex;
    const int k = r.step;
    const int m_id = vertex_count();
    Vertex m;
    m.point = id;
    m.parent = c.parent;
    m.action = c.action;
    m.control = c.control;
    m.steps = k;
    m.cost = vertex(c.parent).cost + k * h_;
    m.swath.assign(c.swath.begin(), c.swath.begin() + (k - 1));
    std::vector<int> rest(c.swath.begin() + k, c.swath.end());
    c.parent = m_id;
    c.steps -= k;
    c.swath = std::move(rest);
    for (std::size_t j = 0; j < m.swath.size(); ++j)
      refs_[static_cast<std::size_t>(m.swath[j])] = {m_id, static_cast<int>(j) + 1};
    for (std::size_t j = 0; j < c.swath.size(); ++j)
      refs_[static_cast<std::size_t>(c.swath[j])] = {r.vertex, static_cast<int>(j) + 1};
    refs_[static_cast<std::size_t>(id)] = {m_id, k};
    refs_[static_cast<std::size_t>(c.point)] = {r.vertex, c.steps};  // c's end, now c.steps after m
    vertices_.push_back(std::move(m));
    ++splits_;
    return m_id;
  }

  /// Adds the edge from vertex `parent`: `action` (candidate index `control`, -1 if none) held
  /// for `path.size() - 1` steps, path[0] the parent's state and path[k] the state after k
  /// steps. Returns the new vertex (at path.back()).
  template <class Path>
  int add_edge(int parent, const Action& action, int control, const Path& path, int steps) {
    Vertex v;
    v.parent = parent;
    v.action = action;
    v.control = control;
    v.steps = steps;
    v.cost = vertex(parent).cost + steps * h_;
    const int v_id = vertex_count();
    v.swath.reserve(static_cast<std::size_t>(steps > 0 ? steps - 1 : 0));
    for (int k = 1; k < steps; ++k) v.swath.push_back(add_point(path[static_cast<std::size_t>(k)], v_id, k));
    v.point = add_point(path[static_cast<std::size_t>(steps)], v_id, steps);
    vertices_.push_back(std::move(v));
    return v_id;
  }

  /// The vertices from the root to v, root first.
  std::vector<int> path_to(int v) const {
    std::vector<int> out;
    for (; v >= 0; v = vertex(v).parent) out.push_back(v);
    return {out.rbegin(), out.rend()};
  }

  std::uint64_t splits() const { return splits_; }

  /// The tree for plotting (common.hpp, PlanTree).
  PlanTree<State, Action> export_tree() const {
    PlanTree<State, Action> t;
    t.states.reserve(vertices_.size());
    t.parents.reserve(vertices_.size());
    t.actions.reserve(vertices_.size());
    t.durations.reserve(vertices_.size());
    t.swath_begin.reserve(vertices_.size() + 1);
    for (const Vertex& v : vertices_) {
      t.states.push_back(point(v.point));
      t.parents.push_back(v.parent);
      t.actions.push_back(v.action);
      t.durations.push_back(v.steps * h_);
      t.swath_begin.push_back(t.swath.size());
      for (const int id : v.swath) t.swath.push_back(point(id));
    }
    t.swath_begin.push_back(t.swath.size());
    return t;
  }

private:
  // A point of edge `vertex` after `step` steps, indexed at multiples of the stride (the root too).
  int add_point(const State& x, int vertex, int step) {
    const int id = point_count();
    if (step % stride_ == 0) {
      key_.push_back(kd_.add(x));
      indexed_.push_back(id);
    } else {
      key_.push_back(-1);
    }
    points_.push_back(x);
    refs_.push_back({vertex, step});
    return id;
  }
  int key_of(int id) const { return key_[static_cast<std::size_t>(id)]; }
  nn::Neighbor to_point(nn::Neighbor n) const {
    if (n.id >= 0) n.id = indexed_[static_cast<std::size_t>(n.id)];
    return n;
  }

  nn::KdTree<State::RowsAtCompileTime> kd_;
  mutable std::vector<nn::Neighbor> scratch_;  // k_nearest answers of nearest(x, metric)
  double h_;
  int stride_;
  std::vector<int> key_;      // point id -> KdTree id (-1: not indexed)
  std::vector<int> indexed_;  // KdTree id -> point id
  std::vector<Vertex> vertices_;
  std::vector<State> points_;
  std::vector<PointRef> refs_;
  std::uint64_t splits_ = 0;
};

}  // namespace kinoplan::planners
