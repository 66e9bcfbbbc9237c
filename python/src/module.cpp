// kinoplan._core: the compiled half of the Python package.
#include "bind_system.hpp"

PYBIND11_MODULE(_core, m) {
  m.doc() = "kinoplan's compiled core. Use the package `kinoplan`, not this module directly.";
  m.attr("__version__") = kinoplan::version();
  m.def("version", &kinoplan::version, "The C++ library version.");
  auto systems = m.def_submodule("systems", "The differential models of Chapter 13.");
  kinoplan::python::bind_basic_systems(systems);
  kinoplan::python::bind_integrator_chains(systems);
  kinoplan::python::bind_newton_euler(systems);
  kinoplan::python::bind_wheeled(systems);
  kinoplan::python::bind_phase_models(systems);
  auto games = m.def_submodule("games", "The differential games of Section 13.5: x' = f(x, u, v).");
  kinoplan::python::bind_lagrangian_games(systems, games);
  auto curves = m.def_submodule("curves", "The optimal curves of Section 15.3: Dubins, Reeds-Shepp, Balkcom-Mason.");
  kinoplan::python::bind_curves(curves);
  kinoplan::python::bind_collision(m);
  kinoplan::python::bind_planners(m);
  auto lattice = m.def_submodule("lattice", "Motion-primitive sets for (x, y, theta) lattices (Section 14.2.3).");
  kinoplan::python::bind_lattice(lattice);
  auto feedback = m.def_submodule("feedback", "Feedback planning by value iteration with interpolation (Section 14.5).");
  kinoplan::python::bind_feedback(feedback);
}
