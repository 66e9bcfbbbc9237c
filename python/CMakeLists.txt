# The Python extension kinoplan._core (pybind11 >= 2.12 from PyPI: Debian's 2.10 crashes with NumPy 2).
find_package(Python 3.8 REQUIRED COMPONENTS Interpreter Development.Module)
if(NOT pybind11_DIR)
  execute_process(COMMAND "${Python_EXECUTABLE}" -m pybind11 --cmakedir
                  OUTPUT_VARIABLE pybind11_DIR OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "pybind11 is not installed for ${Python_EXECUTABLE}: pip install 'pybind11>=2.12'")
  endif()
endif()
find_package(pybind11 2.12 CONFIG REQUIRED)

pybind11_add_module(_core
  src/module.cpp
  src/bind_basic_systems.cpp
  src/bind_integrator_chains.cpp
  src/bind_newton_euler.cpp
  src/bind_wheeled.cpp
  src/bind_phase_models.cpp
  src/bind_lagrangian_games.cpp
  src/bind_curves.cpp
  src/bind_collision.cpp
  src/bind_planners.cpp
  src/bind_feedback.cpp
  src/bind_lattice.cpp)
target_link_libraries(_core PRIVATE kinoplan kinoplan_project_flags)
if(SKBUILD)
  install(TARGETS _core DESTINATION kinoplan)
  # The built-in scenarios ship inside the package (kinoplan/data/scenarios, see scenarios.py).
  install(DIRECTORY "${PROJECT_SOURCE_DIR}/data/scenarios" DESTINATION kinoplan/data)
endif()
