#pragma once
/// \file verify.hpp
/// Step 5 of the general framework of Section 14.3.4, shared by the tree planners (rdt.hpp,
/// sst.hpp, est.hpp): a plan found in the search graph is an action trajectory; before it is
/// declared a solution it is re-simulated from x_I with the planner's integrator (RK4, (14.18))
/// and fixed step h by kinoplan::simulate and re-checked with checker.trajectory_valid and
/// Goal::contains ("If it is verified by the system simulator that x~(x_I, u~) is
/// violation-free and the final state still lies in X_G, then a solution can be declared").
///
/// Also here: recording a verified solution in PlanResult (result.solutions, the on_solution
/// callback), and the export of a tree of motion primitives ("apply u for k steps of h") to
/// PlanTree for plotting, with the swath states at the integration steps recomputed, and the
/// check that random controls can be drawn from U.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include "kinoplan/core/concepts.hpp"
#include "kinoplan/core/errors.hpp"
#include "kinoplan/core/goal.hpp"
#include "kinoplan/core/trajectory.hpp"
#include "kinoplan/planners/common.hpp"
#include "kinoplan/sim/integrators.hpp"
#include "kinoplan/sim/simulate.hpp"

namespace kinoplan::planners::detail {

/// Re-simulates the action trajectory `controls` (moved into plan.controls) from x0 with RK4 and
/// step h (kinoplan::simulate: a segment of duration d in ceil(d / h) equal substeps, so
/// durations need not be multiples of h). Fills plan.controls, plan.trajectory, plan.cost (= the
/// duration of the controls) and plan.goal_distance; `in_goal` tells whether the re-simulated
/// final state lies in X_G. Returns whether the re-simulated trajectory is valid
/// (checker.trajectory_valid). Used directly by the steering planners (steer.hpp).
template <System S, class Checker>
bool verify_controls(const S& sys, const Checker& checker, const Goal& goal, const typename S::State& x0,
                     ActionTrajectoryOf<S> controls, double h, PlanResult<S>& plan, bool& in_goal) {
  plan.controls = std::move(controls);
  RK4 integrator;
  plan.trajectory = simulate(sys, x0, plan.controls, integrator, h);
  const auto& final_state = plan.trajectory.final_state();
  in_goal = goal.contains(final_state);
  plan.goal_distance = goal.distance(final_state);
  plan.cost = plan.controls.duration();
  return checker.trajectory_valid(plan.trajectory).valid;
}

/// The action trajectory of the plan made of `edges` (root first; each (action, steps): the
/// action held for steps * h), consecutive equal actions merged into one segment.
template <class Action>
ActionTrajectory<Action::RowsAtCompileTime> edge_controls(const std::vector<std::pair<Action, int>>& edges, double h) {
  ActionTrajectory<Action::RowsAtCompileTime> controls;
  std::size_t j = 0;
  while (j < edges.size()) {
    int steps = edges[j].second;
    std::size_t k = j + 1;
    while (k < edges.size() && edges[k].first == edges[j].first) steps += edges[k++].second;
    controls.append(edges[j].first, steps * h);
    j = k;
  }
  return controls;
}

/// Re-simulates the plan made of `edges` (edge_controls) from x0 with RK4 and step h. Fills
/// plan.controls, plan.trajectory, plan.cost (= the duration of the controls) and
/// plan.goal_distance; `in_goal` tells whether the re-simulated final state lies in X_G. Returns
/// whether the re-simulated trajectory is valid (checker.trajectory_valid).
template <System S, class Checker>
bool verify_plan(const S& sys, const Checker& checker, const Goal& goal, const typename S::State& x0,
                 const std::vector<std::pair<typename S::Action, int>>& edges, double h, PlanResult<S>& plan,
                 bool& in_goal) {
  return verify_controls(sys, checker, goal, x0, edge_controls(edges, h), h, plan, in_goal);
}

/// Makes the verified exact plan `plan` the solution in `result` and records it (time: seconds
/// since `start_time`) in result.solutions and through options.on_solution.
template <System S>
void record_solution(PlanResult<S>& result, PlanResult<S>&& plan, std::chrono::steady_clock::time_point start_time,
                     const PlannerOptions& options) {
  result.controls = std::move(plan.controls);
  result.trajectory = std::move(plan.trajectory);
  result.goal_distance = plan.goal_distance;
  result.cost = plan.cost;
  result.solved = result.exact = true;
  const SolutionRecord record{
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_time).count(), result.cost};
  result.solutions.push_back(record);
  if (options.on_solution) options.on_solution(record);
}

/// Section 14.3.4 step 5 for a candidate solution, the action trajectory `controls`: re-simulated
/// from x0 and re-checked (verify_controls); when it is valid and ends in X_G it becomes the
/// solution (record_solution), otherwise stats.rejected_solutions counts it (rounding may put a
/// state on the boundary of X_G just outside) and the search goes on. Returns whether it was
/// accepted.
template <System S, class Checker>
bool accept_controls(const S& sys, const Checker& checker, const Goal& goal, const typename S::State& x0,
                     ActionTrajectoryOf<S> controls, double h, PlanResult<S>& result,
                     std::chrono::steady_clock::time_point start_time, const PlannerOptions& options,
                     PlannerStats& stats) {
  PlanResult<S> plan;
  bool in_goal = false;
  if (!verify_controls(sys, checker, goal, x0, std::move(controls), h, plan, in_goal) || !in_goal) {
    ++stats.rejected_solutions;
    return false;
  }
  record_solution(result, std::move(plan), start_time, options);
  return true;
}

/// accept_controls for the plan of `edges` (root first; edge_controls).
template <System S, class Checker>
bool accept_solution(const S& sys, const Checker& checker, const Goal& goal, const typename S::State& x0,
                     const std::vector<std::pair<typename S::Action, int>>& edges, double h, PlanResult<S>& result,
                     std::chrono::steady_clock::time_point start_time, const PlannerOptions& options,
                     PlannerStats& stats) {
  return accept_controls(sys, checker, goal, x0, edge_controls(edges, h), h, result, start_time, options, stats);
}

/// No verified solution: the action trajectory `controls` (to the point of the graph nearest
/// X_G) re-simulated and re-checked into `result` (solved, exact when it ends in X_G); when it is
/// not valid, no plan is returned and `why` says so.
template <System S, class Checker>
void approximate_controls(const S& sys, const Checker& checker, const Goal& goal, const typename S::State& x0,
                          ActionTrajectoryOf<S> controls, double h, PlanResult<S>& result, std::string& why) {
  bool in_goal = false;
  if (verify_controls(sys, checker, goal, x0, std::move(controls), h, result, in_goal)) {
    result.solved = true;
    result.exact = in_goal;
  } else {
    result.controls = ActionTrajectoryOf<S>();
    why = "verification failed: the re-simulated plan to the point nearest the goal is not valid (" + why + ")";
  }
}

/// approximate_controls for the plan of `edges` (root first; edge_controls).
template <System S, class Checker>
void approximate_solution(const S& sys, const Checker& checker, const Goal& goal, const typename S::State& x0,
                          const std::vector<std::pair<typename S::Action, int>>& edges, double h,
                          PlanResult<S>& result, std::string& why) {
  approximate_controls(sys, checker, goal, x0, edge_controls(edges, h), h, result, why);
}

/// The edges (action, steps) from the root, node 0, to node v of a tree kept as an array of nodes
/// with `parent`, `action` and `steps` (the edge into the node), root first.
template <class Nodes>
auto node_edges(const Nodes& nodes, int v) {
  using Action = std::decay_t<decltype(nodes[0].action)>;
  std::vector<std::pair<Action, int>> edges;
  for (; v > 0; v = nodes[static_cast<std::size_t>(v)].parent)
    edges.emplace_back(nodes[static_cast<std::size_t>(v)].action, nodes[static_cast<std::size_t>(v)].steps);
  std::reverse(edges.begin(), edges.end());
  return edges;
}

/// A tree of motion primitives as a PlanTree: `count` vertices, vertex 0 the root; state(v),
/// parent(v) (< v is not required, -1 for the root), action(v) and steps(v) (the edge into v lasts
/// steps(v) * h). The swath of each edge (its states at the interior integration steps) is
/// recomputed by integrating action(v) from the parent's state with RK4 and step h, exactly as
/// the planners integrate edges.
template <System S, class StateOf, class ParentOf, class ActionOf, class StepsOf>
PlanTree<typename S::State, typename S::Action> export_primitive_tree(const S& sys, double h, int count,
                                                                      StateOf&& state, ParentOf&& parent,
                                                                      ActionOf&& action, StepsOf&& steps) {
  using State = typename S::State;
  PlanTree<State, typename S::Action> t;
  const auto n = static_cast<std::size_t>(count);
  t.states.reserve(n);
  t.parents.reserve(n);
  t.actions.reserve(n);
  t.durations.reserve(n);
  t.swath_begin.reserve(n + 1);
  RK4 integrator;
  for (int v = 0; v < count; ++v) {
    t.states.push_back(state(v));
    t.parents.push_back(parent(v));
    t.actions.push_back(action(v));
    const int k = steps(v);
    t.durations.push_back(k * h);
    t.swath_begin.push_back(t.swath.size());
    if (parent(v) >= 0 && k > 1)
      integrator.integrate(sys, state(parent(v)), action(v), k * h, k, [&](int i, const State& x) {
        if (i < k) t.swath.push_back(x);
      });
  }
  t.swath_begin.push_back(t.swath.size());
  return t;
}

/// Appends tree `b` to `t` (b's vertices after t's, its parents shifted, its root keeping parent
/// -1): the bidirectional planners' two trees in one PlanTree.
template <class State, class Action>
void append_tree(PlanTree<State, Action>& t, const PlanTree<State, Action>& b) {
  const int offset = static_cast<int>(t.states.size());
  const std::size_t swath_offset = t.swath.size();
  t.swath_begin.pop_back();
  for (std::size_t v = 0; v < b.states.size(); ++v) {
    t.states.push_back(b.states[v]);
    t.parents.push_back(b.parents[v] < 0 ? -1 : b.parents[v] + offset);
    t.actions.push_back(b.actions[v]);
    t.durations.push_back(b.durations[v]);
    t.swath_begin.push_back(b.swath_begin[v] + swath_offset);
  }
  t.swath.insert(t.swath.end(), b.swath.begin(), b.swath.end());
  t.swath_begin.push_back(t.swath.size());
}

/// Throws (naming `where`) unless random controls can be drawn from the action set: U finite, or
/// each coordinate of its box bounded or restricted to listed values (random_control, rdt.hpp).
template <class Set>
void require_random_controls(const Set& set, std::string_view where) {
  if (set.is_finite()) return;
  for (int i = 0; i < set.dim(); ++i)
    if (set.values(i).empty() && !(std::isfinite(set.lower()(i)) && std::isfinite(set.upper()(i))))
      check::fail(where, "random controls need a bounded action set, coordinate " + std::to_string(i) +
                             " is unbounded");
}

/// The argument checks shared by the planners: options, start (dimension, finite, valid), goal
/// dimension; messages name `where`. Returns x_I normalised.
template <System S, class Checker>
typename S::State checked_start(const S& sys, const Checker& checker, const typename S::State& start, const Goal& goal,
                                const PlannerOptions& options, const char* where) {
  options.validate(where);
  check::dimension(start.size(), sys.state_dim(), where, "start");
  check::finite(start, where, "start");
  check::dimension(goal.dim(), sys.state_dim(), where, "goal");
  typename S::State x0 = start;
  sys.topology().normalize(x0);
  if (!checker.is_valid(x0))
    check::fail(where, "start is not valid (in collision, outside the bounds or violating a phase constraint)");
  if (options.local_planner == LocalPlanner::random_control || options.random_controls > 0)
    require_random_controls(sys.action_set(), where);
  return x0;
}

}  // namespace kinoplan::planners::detail
