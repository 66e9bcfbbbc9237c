#pragma once
/// \file reachability.hpp
/// The reachability tree and the reachability graph of the discrete-time model (Section 14.2.2).
///
/// With a finite action set U_d and a constant action held over each Delta t, the states reachable
/// in k stages from x_I are the vertices of the reachability tree T_R: its root is x_I, and every
/// vertex x of stage k - 1 has one child per u in U_d, the state reached from x by holding u for
/// Delta t (integrated by RK4 at step <= h). Stage k therefore adds |U_d|^k new vertices
/// (Example 14.4: three actions give 3^k, and 1 + 3 + 9 + 27 + 81 = 121 vertices after four
/// stages). "If the same state is reached from multiple action sequences, then only one vertex
/// needs to be represented" (after Example 14.4): with a merge radius r > 0, a state within
/// topology distance r of a vertex already in the graph is not added, which gives the
/// reachability graph; on a lattice (Section 14.2.3) it grows polynomially in k instead.
///
/// Obstacles play no part here (the planners of Section 14.4 add them); this is the object the
/// book draws in Figures 14.5, 14.6 and 14.11.

#include <Eigen/Core>
#include <cmath>
#include <string>
#include <vector>

#include "kinoplan/core/concepts.hpp"
#include "kinoplan/core/errors.hpp"
#include "kinoplan/nn/kdtree.hpp"
#include "kinoplan/sim/integrators.hpp"

namespace kinoplan::planners {

/// A reachability tree or graph, stage by stage.
template <class State>
struct ReachabilityGraph {
  struct Vertex {
    State state;
    int parent = -1;  ///< the vertex it was reached from (-1: the root x_I)
    int action = -1;  ///< the index in U_d of the action held from the parent
    int stage = 0;    ///< the number of stages from x_I at which it was first reached
  };
  std::vector<Vertex> vertices;
  /// The vertices first reached at stage k are vertices[stage_begin[k] .. stage_begin[k + 1]),
  /// for k = 0 .. stages() (stage 0 is the root alone).
  std::vector<int> stage_begin;

  int stages() const { return static_cast<int>(stage_begin.size()) - 2; }
  /// The number of vertices first reached at stage k (0 <= k <= stages()).
  int new_vertices(int k) const {
    if (k < 0 || k > stages())
      check::fail("ReachabilityGraph::new_vertices", "stage " + std::to_string(k) + " is not in [0, " +
                                                         std::to_string(stages()) + "]");
    return stage_begin[static_cast<std::size_t>(k) + 1] - stage_begin[static_cast<std::size_t>(k)];
  }
};

/// The reachability tree (merge_radius = 0) or graph (merge_radius > 0) of `stages` stages from
/// x_I under the actions U_d, each held for dt, integrated by RK4 with steps of at most `step`.
/// Throws kinoplan::invalid_argument for an empty U_d, actions or x_I of the wrong dimension or not
/// finite, dt or step not positive and finite, a negative merge radius, or a tree of more than
/// max_vertices vertices.
template <System S>
ReachabilityGraph<typename S::State> reachability_graph(const S& sys, const typename S::State& x_initial,
                                                        const std::vector<typename S::Action>& actions, double dt,
                                                        int stages, double step, double merge_radius = 0.0,
                                                        int max_vertices = 10'000'000) {
  using State = typename S::State;
  static constexpr const char* where = "reachability_graph";
  check::dimension(x_initial.size(), sys.state_dim(), where, "x_initial");
  check::finite(x_initial, where, "x_initial");
  if (actions.empty()) check::fail(where, "the action set U_d is empty");
  for (std::size_t i = 0; i < actions.size(); ++i) {
    check::dimension(actions[i].size(), sys.action_dim(), where, "action " + std::to_string(i));
    check::finite(actions[i], where, "action " + std::to_string(i));
  }
  check::positive(dt, where, "dt");
  check::positive(step, where, "step");
  check::non_negative(merge_radius, where, "merge_radius");
  if (stages < 0) check::fail(where, "stages must be >= 0, got " + std::to_string(stages));
  if (max_vertices < 1) check::fail(where, "max_vertices must be >= 1, got " + std::to_string(max_vertices));

  if (merge_radius == 0.0) {  // the tree's size is known: refuse before building it
    double total = 1.0, layer = 1.0;
    for (int k = 1; k <= stages && total <= max_vertices; ++k) total += layer *= static_cast<double>(actions.size());
    if (total > max_vertices)
      check::fail(where, "the tree of " + std::to_string(stages) + " stages has more than max_vertices = " +
                             std::to_string(max_vertices) + " vertices (|U_d|^k grows fast; merge or take fewer stages)");
  }
  ReachabilityGraph<State> graph;
  State root = x_initial;
  sys.topology().normalize(root);
  graph.vertices.push_back({root, -1, -1, 0});
  graph.stage_begin = {0, 1};
  const bool merging = merge_radius > 0.0;
  nn::KdTree<State::RowsAtCompileTime> index(sys.topology());
  if (merging) index.add(root);
  const int substeps = substeps_for(dt, step);
  RK4 integrator;
  for (int k = 1; k <= stages; ++k) {
    const int begin = graph.stage_begin[static_cast<std::size_t>(k) - 1];
    const int end = graph.stage_begin[static_cast<std::size_t>(k)];
    for (int parent = begin; parent < end; ++parent) {
      for (std::size_t a = 0; a < actions.size(); ++a) {
        State x = integrator.integrate(sys, graph.vertices[static_cast<std::size_t>(parent)].state, actions[a], dt,
                                       substeps, DiscardOutput{});
        sys.topology().normalize(x);
        if (merging) {
          if (index.nearest(x).distance <= merge_radius) continue;
          index.add(x);
        }
        if (static_cast<int>(graph.vertices.size()) >= max_vertices)
          check::fail(where, "more than max_vertices = " + std::to_string(max_vertices) + " vertices by stage " +
                                 std::to_string(k) + " (|U_d|^k grows fast; merge or take fewer stages)");
        graph.vertices.push_back({x, parent, static_cast<int>(a), k});
      }
    }
    graph.stage_begin.push_back(static_cast<int>(graph.vertices.size()));
  }
  return graph;
}

}  // namespace kinoplan::planners
