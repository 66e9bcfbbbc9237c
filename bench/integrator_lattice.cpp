// `kinoplan-bench integrator-lattice`: the speed-adaptive ("conveyor belt") integrator lattice of
// Implementation 10 against the uniform lattice (planners/lattice.hpp), on the same problems in
// the same run. No other library has these lattices (OMPL's control planners on the same point
// mass are in `kinoplan-bench plan --scenarios point_mass_polygons`), so the baseline is our
// uniform lattice of the same Delta t: the scheme the book starts from (Figure 14.13).
//
// Problems: the point mass among polygons (point_mass_polygons: two double integrators, |u_i| <=
// 1, |q'_i| <= 2), from rest to rest. Lattices: adaptive with M = 2 and M = 4 subdivisions of
// Delta t = 1 (steps m Delta t / M, the largest m whose edges stay within the nominal length),
// each against two baselines: the uniform lattice of step Delta t (its coarsest step) and that
// of step Delta t / M (its finest step, everywhere). A* with the minimum-time bound in all cases.
// Then the triple integrator in the same world (point_mass_jerk: |u_i| <= 1, |q'_i|, |q''_i| <=
// 2; Exercise 2) on the uniform lattice at Delta t = 1, ours only.
//
// Rows per problem and lattice: planning time (median over repeats; the search is deterministic,
// so repeats only time it), plan duration (the quality: time-optimal on its lattice), vertices,
// and the spread of the search graph's edge lengths (the longest lattice edge and the
// coefficient of variation of all lattice edges, measured on the closed-form arcs): what
// Implementation 10 asks to equalise.

#include <cmath>
#include <iostream>
#include <string>
#include <vector>

#include <kinoplan/io/scenario.hpp>
#include <kinoplan/planners/lattice.hpp>
#include <kinoplan/planners/plan.hpp>

#include "report.hpp"

namespace kinoplan::bench {
namespace {

struct LatticeMeasurement {
  double seconds = 0.0, duration = 0.0, vertices = 0.0, longest = 0.0, variation = 0.0;  // variation: CV
  bool solved = false;
};

// Length of every lattice edge of a search tree (the polyline through its closed-form swath);
// the goal connections, which end at the goal's centre, and the start's (the start is at rest,
// on the lattice) are left out.
template <class Tree>
std::vector<double> edge_lengths(const Tree& tree, const Eigen::VectorXd& goal_center, int dim) {
  std::vector<double> lengths;
  for (std::size_t v = 1; v < tree.states.size(); ++v) {
    if ((tree.states[v] - goal_center).isZero(0.0)) continue;
    auto previous = tree.states[static_cast<std::size_t>(tree.parents[v])].head(dim).eval();
    double length = 0.0;
    for (std::size_t k = tree.swath_begin[v]; k < tree.swath_begin[v + 1]; ++k) {
      length += (tree.swath[k].head(dim) - previous).norm();
      previous = tree.swath[k].head(dim);
    }
    length += (tree.states[v].head(dim) - previous).norm();
    lengths.push_back(length);
  }
  return lengths;
}

template <class S, class Checker>
LatticeMeasurement run_lattice(const io::Scenario& scenario, const S& sys, const Checker& checker, double dt, int subdivisions,
                       int repeats) {
  planners::PlannerOptions options;
  options.time_limit = 60.0;
  options.max_iterations = 20000000;
  options.primitive_duration = dt;
  // The swath every 1/16 of the finest step: edge lengths to well under 1%.
  options.step = dt / subdivisions / 16.0;
  options.lattice_subdivisions = subdivisions;
  options.max_refinements = 0;
  LatticeMeasurement out;
  std::vector<double> times;
  planners::PlanResult<S> result;
  for (int r = 0; r < repeats; ++r)
    times.push_back(time_once([&] {
      result = planners::lattice(sys, checker, typename S::State(scenario.start), scenario.goal, scenario.bounds,
                                 options);
    }));
  out.seconds = median(times);
  out.solved = result.exact;
  out.duration = result.exact ? result.cost : 0.0;
  out.vertices = static_cast<double>(result.stats.nodes);
  const std::vector<double> lengths = edge_lengths(result.tree, scenario.goal.center(), sys.dim());
  double sum = 0.0, squares = 0.0;
  for (const double l : lengths) {
    out.longest = std::max(out.longest, l);
    sum += l;
    squares += l * l;
  }
  if (!lengths.empty()) {
    const double mean = sum / lengths.size();
    out.variation = std::sqrt(std::max(0.0, squares / lengths.size() - mean * mean)) / mean;
  }
  return out;
}

}  // namespace

std::vector<Comparison> run_integrator_lattice_suite(const Options& options) {
  std::vector<Comparison> rows;
  const int repeats = std::max(1, options.repeats / 2);
  const auto report = [&](const std::string& name, const LatticeMeasurement& run) {
    if (options.progress)
      std::cerr << "integrator-lattice: " << name << ": " << run.seconds << " s, plan " << run.duration << " s, "
                << run.vertices << " vertices, edges <= " << run.longest << " m (CV " << run.variation << ")"
                << (run.solved ? "" : " (unsolved)") << "\n";
  };
  const auto add = [&](const std::string& name, const std::string& baseline, const LatticeMeasurement& ours,
                       const LatticeMeasurement* theirs) {
    const auto row = [&](const std::string& metric, double a, double b) {
      Comparison c;
      c.suite = "integrator-lattice";
      c.problem = name;
      c.metric = metric;
      if (theirs) c.baseline = baseline;
      c.ours = a;
      c.theirs = theirs ? b : 0.0;
      c.repeats = repeats;
      rows.push_back(c);
    };
    row("plans/s", 1.0 / ours.seconds, theirs ? 1.0 / theirs->seconds : 0.0);
    row("plan time s", ours.duration, theirs ? theirs->duration : 0.0);
    row("vertices", ours.vertices, theirs ? theirs->vertices : 0.0);
    row("longest edge m", ours.longest, theirs ? theirs->longest : 0.0);
    row("edge length CV", ours.variation, theirs ? theirs->variation : 0.0);
  };
  // The point mass (Figure 14.13's lattice per axis): the adaptive lattice of M subdivisions
  // against the uniform lattice of Delta t (its coarsest step) and of Delta t / M (its finest).
  const io::Scenario point_mass = io::builtin_scenario("point_mass_polygons");
  io::visit_checker(point_mass, [&](const auto& sys, const auto& checker) {
    using S = std::decay_t<decltype(sys)>;
    if constexpr (planners::detail::is_integrator_chain<S>) {
      const double dt = 1.0;
      const LatticeMeasurement uniform = run_lattice(point_mass, sys, checker, dt, 1, repeats);
      report("point_mass_polygons uniform, Delta t = 1", uniform);
      for (const int m : {2, 4}) {
        const LatticeMeasurement adaptive = run_lattice(point_mass, sys, checker, dt, m, repeats);
        report("point_mass_polygons adaptive, M = " + std::to_string(m), adaptive);
        const LatticeMeasurement fine = run_lattice(point_mass, sys, checker, dt / m, 1, repeats);
        report("point_mass_polygons uniform, Delta t = 1/" + std::to_string(m), fine);
        const std::string name = "point_mass_polygons M=" + std::to_string(m);
        add(name, "uniform lattice, Delta t = 1", adaptive, &uniform);
        add(name, "uniform lattice, Delta t = 1/" + std::to_string(m), adaptive, &fine);
      }
    }
  });
  // The triple integrator (Exercise 2) in the same world on the uniform lattice of Delta t = 1
  // (ours only: no other library has it). Finer lattices are left out: the 6-D lattice grows so
  // fast that Delta t = 1/2, uniform or adaptive (M = 2), exhausts 60 s and 10 million vertices
  // before the goal (measured with this suite).
  const io::Scenario jerk = io::builtin_scenario("point_mass_jerk");
  io::visit_checker(jerk, [&](const auto& sys, const auto& checker) {
    using S = std::decay_t<decltype(sys)>;
    if constexpr (planners::detail::is_integrator_chain<S>) {
      const LatticeMeasurement run = run_lattice(jerk, sys, checker, 1.0, 1, repeats);
      report("point_mass_jerk uniform, Delta t = 1", run);
      add("point_mass_jerk dt=1", "", run, nullptr);
    }
  });
  return rows;
}

}  // namespace kinoplan::bench
