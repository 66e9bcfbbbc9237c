// Simulates a unicycle arc with the installed library and checks it against the closed form;
// loads an installed built-in scenario (FCL, the scenario reader and the installed data folder,
// found through $KINOPLAN_DATA) and checks its start state.
#include <cmath>
#include <cstdio>

#include <kinoplan/kinoplan.hpp>

int main() {
  kinoplan::systems::Unicycle unicycle;
  kinoplan::ActionTrajectory<2> actions;
  actions.append(Eigen::Vector2d(1.0, 0.5), 2.0);
  kinoplan::Cvode cvode;  // exercises the compiled part of the library (SUNDIALS wrapper)
  const auto trajectory = kinoplan::simulate(unicycle, Eigen::Vector3d::Zero(), actions, cvode, 0.1);
  // Arc of radius 2 through 1 rad: (2 sin 1, 2 (1 - cos 1), 1).
  const Eigen::Vector3d exact(2 * std::sin(1.0), 2 * (1 - std::cos(1.0)), 1.0);
  const double error = (trajectory.final_state() - exact).norm();
  std::printf("kinoplan %s: unicycle arc error %.2e\n", kinoplan::version().c_str(), error);
  const auto scenario = kinoplan::io::builtin_scenario("bug_trap");
  const bool start_valid = kinoplan::io::visit_checker(scenario, [&](const auto&, const auto& checker) {
    using State = typename std::decay_t<decltype(checker)>::State;
    return checker.is_valid(State(scenario.start));
  });
  std::printf("scenario %s from %s: start valid %d\n", scenario.name.c_str(),
              kinoplan::io::builtin_scenario_directory().string().c_str(), static_cast<int>(start_valid));
  return error < 1e-6 && start_valid ? 0 : 1;
}
