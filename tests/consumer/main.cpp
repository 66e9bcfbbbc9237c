// Simulates a unicycle arc with the installed library and checks it against the closed form.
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
  return error < 1e-6 ? 0 : 1;
}
