#pragma once
/// \file plan.hpp
/// The planners by name: the names of `kp.plan(scenario, planner=...)` and of
/// `kinoplan-bench plan --planners ...`, and planning a scenario file's problem with one of them.
///
///   name          planner                                                     header
///   rrt           RDT, best control of U_d over Delta t (Figure 14.19)         rdt.hpp
///   rrt-random    RDT, one random control per extension                        rdt.hpp
///   birrt         bidirectional RDT, gap closed by re-simulation (14.3.4)      rdt.hpp
///   rrt-rc        resolution-complete RDT, Delta t and U_d refined (Fig. 14.7)  rdt.hpp
///   sst           Stable Sparse RRT (Li, Littlefield, Bekris 2016), anytime      sst.hpp
///   est           expansive space tree, control-based (Section 14.4.4)         est.hpp
///   potential     randomized potential field with motion primitives (14.4.4)   potential.hpp
///   rrt-steer     RRT connecting exactly with a steering function (14.4.4)     steer.hpp
///   prm-steer     roadmap of exact steering edges, Dijkstra (14.4.4)           steer.hpp
///   rrt*-steer    RRT* (Karaman-Frazzoli) with exact steering, anytime          steer.hpp
///   lattice       A* on the integrator lattices (14.23), or on the acceleration
///                 lattice of a fully actuated arm (Figure 14.15), Section 14.4.1 lattice.hpp
///   cell          cell-based search (Barraquand-Latombe), Figure 14.17           cell.hpp
///   cell-backward cell-based search from X_G in reverse time (14.20)             cell.hpp
///   cell-bidirectional  cell-based search from both ends, gap closed by steering cell.hpp
///   lattice-primitives  weighted A* / ARA* on a motion-primitive lattice over the
///                 rasterised world, simple car only (Section 14.2.3)         lattice_primitives.hpp
///   maneuver-automaton  search over X x M of the car with gears' maneuver automaton
///                 (Figure 14.8), second-order car only                  maneuver_automaton.hpp
///
/// A planner that does not apply to a system (a steering planner for a system without an exact
/// BVP solver) throws kinoplan::invalid_argument saying so.

#include <cstdint>
#include <string>
#include <string_view>
#include <type_traits>
#include <variant>
#include <vector>

#include "kinoplan/collision/segment.hpp"
#include "kinoplan/core/concepts.hpp"
#include "kinoplan/core/errors.hpp"
#include "kinoplan/core/goal.hpp"
#include "kinoplan/io/scenario.hpp"
#include "kinoplan/planners/common.hpp"
#include "kinoplan/planners/cell.hpp"
#include "kinoplan/planners/est.hpp"
#include "kinoplan/planners/lattice.hpp"
#include "kinoplan/planners/lattice_primitives.hpp"
#include "kinoplan/planners/maneuver_automaton.hpp"
#include "kinoplan/planners/potential.hpp"
#include "kinoplan/planners/rdt.hpp"
#include "kinoplan/planners/sst.hpp"
#include "kinoplan/planners/steer.hpp"

namespace kinoplan::planners {

/// The names of the planners `plan` knows, in the order of the table above.
inline const std::vector<std::string>& planner_names() {
  static const std::vector<std::string> names = {"rrt", "rrt-random", "birrt", "rrt-rc", "sst", "est", "potential",
                                                 "rrt-steer", "prm-steer", "rrt*-steer", "lattice", "cell",
                                                 "cell-backward", "cell-bidirectional", "lattice-primitives",
                                                 "maneuver-automaton"};
  return names;
}

/// A PlannerOptions field that can be set by name (kp.plan's keyword options, kinoplan-bench's
/// --option name=value): the member, one of four kinds.
struct PlannerOptionField {
  std::string_view name;
  std::variant<double PlannerOptions::*, std::uint64_t PlannerOptions::*, int PlannerOptions::*,
               bool PlannerOptions::*>
      member;
};

/// The options settable by name (all but seed, time_limit, cancel, local_planner, which is the
/// planner name's business, and the callbacks). Their values are checked by
/// PlannerOptions::validate when a planner starts.
inline const std::vector<PlannerOptionField>& planner_option_fields() {
  using O = PlannerOptions;
  static const std::vector<PlannerOptionField> fields = {
      {"max_iterations", &O::max_iterations},
      {"goal_bias", &O::goal_bias},
      {"primitive_duration", &O::primitive_duration},
      {"step", &O::step},
      {"max_candidates", &O::max_candidates},
      {"grid_candidates", &O::grid_candidates},
      {"random_controls", &O::random_controls},
      {"obstacle_fraction", &O::obstacle_fraction},
      {"clip_at_sample", &O::clip_at_sample},
      {"swath_stride", &O::swath_stride},
      {"curve_metric", &O::curve_metric},
      {"curve_candidates", &O::curve_candidates},
      {"block_sum_metric", &O::block_sum_metric},
      {"goal_steer", &O::goal_steer},
      {"progress_interval", &O::progress_interval},
      {"selection_radius", &O::selection_radius},
      {"pruning_radius", &O::pruning_radius},
      {"stop_at_first_solution", &O::stop_at_first_solution},
      {"max_edge_duration", &O::max_edge_duration},
      {"density_cell_size", &O::density_cell_size},
      {"connection_tolerance", &O::connection_tolerance},
      {"resolution_iterations", &O::resolution_iterations},
      {"max_models", &O::max_models},
      {"lattice_search", &O::lattice_search},
      {"max_refinements", &O::max_refinements},
      {"lattice_subdivisions", &O::lattice_subdivisions},
      {"lattice_action_levels", &O::lattice_action_levels},
      {"cells_per_axis", &O::cells_per_axis},
      {"lattice_headings", &O::lattice_headings},
      {"lattice_resolution", &O::lattice_resolution},
      {"lattice_weight", &O::lattice_weight},
      {"lattice_reverse_cost", &O::lattice_reverse_cost},
      {"lattice_anytime", &O::lattice_anytime},
  };
  return fields;
}

/// The field named `name`, or nullptr.
inline const PlannerOptionField* find_planner_option(std::string_view name) {
  for (const PlannerOptionField& f : planner_option_fields())
    if (f.name == name) return &f;
  return nullptr;
}

/// "seed, time_limit, max_iterations, ...": every option name, for error messages.
inline std::string planner_option_list() {
  std::string out = "seed, time_limit";
  for (const PlannerOptionField& f : planner_option_fields()) out += ", " + std::string(f.name);
  return out;
}

namespace detail {
/// The point mass in the plane as io::visit_checker gives it (a fixed-size IntegratorChain).
using PlanarPointMass = systems::IntegratorChain<2, 2>;

[[noreturn]] inline void unknown_planner(std::string_view where, std::string_view planner) {
  std::string known;
  for (const std::string& n : planner_names()) known += (known.empty() ? "" : ", ") + n;
  check::fail(where, "unknown planner '" + std::string(planner) + "' (known: " + known + ")");
}
}  // namespace detail

/// Plans from `start` to `goal` with the planner named `planner` (see the table), sampling in
/// `sample_bounds`. Throws kinoplan::invalid_argument for an unknown name, a planner that does not
/// apply to S, and whatever the planner refuses (bad options, start not valid, ...).
template <System S, class Checker>
  requires PlanningChecker<Checker, S>
PlanResult<S> plan(std::string_view planner, const S& sys, const Checker& checker, const typename S::State& start,
                   const Goal& goal, const collision::StateBounds& sample_bounds, const PlannerOptions& options) {
  if (planner == "rrt" || planner == "rrt-random") {
    PlannerOptions o = options;
    o.local_planner = planner == "rrt" ? LocalPlanner::best_control : LocalPlanner::random_control;
    return rdt(sys, checker, start, goal, sample_bounds, o);
  }
  if (planner == "birrt") return rdt_bidirectional(sys, checker, start, goal, sample_bounds, options);
  if (planner == "rrt-rc") return rdt_resolution_complete(sys, checker, start, goal, sample_bounds, options);
  if (planner == "sst") return sst(sys, checker, start, goal, sample_bounds, options);
  if (planner == "rrt-steer") return rrt_steer(sys, checker, start, goal, sample_bounds, options);
  if (planner == "prm-steer") return prm_steer(sys, checker, start, goal, sample_bounds, options);
  if (planner == "rrt*-steer") return rrt_star_steer(sys, checker, start, goal, sample_bounds, options);
  if (planner == "est") return est(sys, checker, start, goal, sample_bounds, options);
  if (planner == "potential") return potential(sys, checker, start, goal, sample_bounds, options);
  if (planner == "lattice") return lattice(sys, checker, start, goal, sample_bounds, options);
  if (planner == "cell") return cell_search(sys, checker, start, goal, sample_bounds, options);
  if (planner == "cell-backward")
    return cell_search(sys, checker, start, goal, sample_bounds, options, CellDirection::backward);
  if (planner == "cell-bidirectional")
    return cell_search(sys, checker, start, goal, sample_bounds, options, CellDirection::bidirectional);
  if (planner == "lattice-primitives") {
    if constexpr (std::is_same_v<S, systems::SimpleCar> && detail::PlanarWorldChecker<Checker>)
      return lattice_primitives(sys, checker, start, goal, sample_bounds, options);
    else
      check::fail("lattice-primitives", "applies to the simple car (SimpleCar) in a planar world only");
  }
  if (planner == "maneuver-automaton") {
    if constexpr (std::is_same_v<S, systems::SecondOrderCar>) {
      options.validate("maneuver-automaton");
      const auto automaton = default_car_with_gears(sys, options.step);
      return maneuver_search(sys, checker, automaton, start, goal, sample_bounds, options);
    } else {
      check::fail("maneuver-automaton", "applies to the second-order car (SecondOrderCar) only: its automaton is the "
                                        "car with gears");
    }
  }
  detail::unknown_planner("plan", planner);
}

/// The (system, checker) pairs of io::visit_checker: every system a scenario file can name, with the
/// checker a scenario gives it (the point mass in the plane has its own fixed-size type). `plan` is
/// compiled for these once, into the library (src/planners/plan_*.cpp), rather than in every
/// program that plans a scenario: instantiating all ten planners for all of them costs about 90 s
/// of compiling at -O3, and five minutes under the sanitizers.
///   X(system type, checker type)
/// in five groups, one per library source file, so that a build on several cores compiles them in
/// parallel.
#define KINOPLAN_PLAN_PAIRS_CARS(X) \
  X(::kinoplan::systems::Unicycle, ::kinoplan::collision::PlanarValidityChecker<::kinoplan::systems::Unicycle>) \
  X(::kinoplan::systems::SimpleCar, ::kinoplan::collision::PlanarValidityChecker<::kinoplan::systems::SimpleCar>)
#define KINOPLAN_PLAN_PAIRS_DRIVES(X) \
  X(::kinoplan::systems::DifferentialDrive, ::kinoplan::collision::PlanarValidityChecker<::kinoplan::systems::DifferentialDrive>) \
  X(::kinoplan::systems::TrailerCar, ::kinoplan::collision::PlanarValidityChecker<::kinoplan::systems::TrailerCar>)
#define KINOPLAN_PLAN_PAIRS_INTEGRATORS(X) \
  X(::kinoplan::systems::IntegratorChain<>, ::kinoplan::collision::PlanarValidityChecker<::kinoplan::systems::IntegratorChain<>>) \
  X(::kinoplan::planners::detail::PlanarPointMass, ::kinoplan::collision::PlanarValidityChecker<::kinoplan::planners::detail::PlanarPointMass>)
#define KINOPLAN_PLAN_PAIRS_BODIES(X) \
  X(::kinoplan::systems::RigidBody3D, ::kinoplan::collision::SpatialValidityChecker<::kinoplan::systems::RigidBody3D>) \
  X(::kinoplan::systems::SecondOrderCar, ::kinoplan::collision::PlanarValidityChecker<::kinoplan::systems::SecondOrderCar>)
#define KINOPLAN_PLAN_PAIRS_ARMS(X) \
  X(::kinoplan::systems::TwoLinkArm, ::kinoplan::collision::PlanarValidityChecker<::kinoplan::systems::TwoLinkArm>) \
  X(::kinoplan::systems::PlanarArm, ::kinoplan::collision::PlanarValidityChecker<::kinoplan::systems::PlanarArm>)
#define KINOPLAN_SCENARIO_PLANNING_PAIRS(X) \
  KINOPLAN_PLAN_PAIRS_CARS(X) \
  KINOPLAN_PLAN_PAIRS_DRIVES(X) \
  KINOPLAN_PLAN_PAIRS_INTEGRATORS(X) \
  KINOPLAN_PLAN_PAIRS_BODIES(X) \
  KINOPLAN_PLAN_PAIRS_ARMS(X)

/// `plan` for one (system, checker) pair: an explicit instantiation declaration (with `extern`) or
/// definition (without).
#define KINOPLAN_PLAN_INSTANTIATION(S, C)                                                                 \
  template ::kinoplan::planners::PlanResult<S> kinoplan::planners::plan<S, C>(                             \
      std::string_view, const S&, const C&, const typename S::State&, const ::kinoplan::Goal&,            \
      const ::kinoplan::collision::StateBounds&, const ::kinoplan::planners::PlannerOptions&);
#define KINOPLAN_EXTERN_PLAN_INSTANTIATION(S, C) extern KINOPLAN_PLAN_INSTANTIATION(S, C)

/// Plans the problem of a scenario (its system, checker, start, goal and bounds as sample bounds)
/// with `planner` and calls f(sys, checker, result) with the concrete system, its checker and the
/// PlanResult<S>; returns what f returns. The checker refers to the scenario's world.
template <class F>
decltype(auto) plan_scenario(const io::Scenario& scenario, std::string_view planner, const PlannerOptions& options,
                             F&& f) {
  bool known = false;
  for (const std::string& n : planner_names()) known = known || n == planner;
  if (!known) detail::unknown_planner("plan", planner);
  return io::visit_checker(scenario, [&](const auto& sys, const auto& checker) -> decltype(auto) {
    using S = std::decay_t<decltype(sys)>;
    const typename S::State x0 = scenario.start;
    auto result = plan(planner, sys, checker, x0, scenario.goal, scenario.bounds, options);
    return f(sys, checker, std::move(result));
  });
}

}  // namespace kinoplan::planners

// Compiled once, in the library (src/planners/plan_*.cpp).
KINOPLAN_SCENARIO_PLANNING_PAIRS(KINOPLAN_EXTERN_PLAN_INSTANTIATION)
