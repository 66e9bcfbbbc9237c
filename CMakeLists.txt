cmake_minimum_required(VERSION 3.20)
project(kinoplan VERSION 0.1.0 DESCRIPTION "Motion planning under differential constraints" LANGUAGES CXX)

# C++20 unless the caller chose a (newer) standard with -DCMAKE_CXX_STANDARD.
if(NOT DEFINED CMAKE_CXX_STANDARD)
  set(CMAKE_CXX_STANDARD 20)
endif()
if(CMAKE_CXX_STANDARD LESS 20)
  message(FATAL_ERROR "kinoplan needs C++20 or newer, got CMAKE_CXX_STANDARD=${CMAKE_CXX_STANDARD}")
endif()
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(KINOPLAN_BUILD_TESTS "Build the C++ tests (Catch2, CTest)" ON)
option(KINOPLAN_BUILD_PYTHON "Build the Python extension kinoplan._core" OFF)
option(KINOPLAN_BUILD_BENCH "Build kinoplan-bench (needs OMPL)" ON)
option(KINOPLAN_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(KINOPLAN_UNITY_TESTS "Compile the C++ test programs as unity builds (faster to build from scratch)" ON)

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(KinoplanDependencies)
include(KinoplanProjectFlags)

if(KINOPLAN_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

# A libkinoplan.a already built from this source tree with the same compiler and flags (scripts/build
# passes build/release's to the pip build, so that the library is compiled once, not twice).
set(KINOPLAN_PREBUILT_LIBRARY "" CACHE FILEPATH "Use this libkinoplan.a instead of compiling the library")

if(KINOPLAN_PREBUILT_LIBRARY)
  if(NOT EXISTS "${KINOPLAN_PREBUILT_LIBRARY}")
    message(FATAL_ERROR "KINOPLAN_PREBUILT_LIBRARY: no file ${KINOPLAN_PREBUILT_LIBRARY}")
  endif()
  if(KINOPLAN_BUILD_TESTS OR KINOPLAN_BUILD_BENCH)
    message(FATAL_ERROR "KINOPLAN_PREBUILT_LIBRARY is for the Python extension alone: turn tests and bench off")
  endif()
  add_library(kinoplan STATIC IMPORTED GLOBAL)
  set_target_properties(kinoplan PROPERTIES IMPORTED_LOCATION "${KINOPLAN_PREBUILT_LIBRARY}")
  target_compile_features(kinoplan INTERFACE cxx_std_20)
  target_include_directories(kinoplan INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(kinoplan INTERFACE Eigen3::Eigen SUNDIALS::cvode SUNDIALS::nvecserial SUNDIALS::sunlinsoldense
                                           SUNDIALS::sunmatrixdense fcl)
else()
  # ---- the library: headers plus the compiled wrappers of src/ ---------------------------------
  configure_file(src/version.cpp.in "${CMAKE_CURRENT_BINARY_DIR}/generated/version.cpp" @ONLY)
  add_library(kinoplan STATIC src/cvode.cpp src/trig.cpp src/collision/shapes.cpp src/collision/world2d.cpp src/io/scenario.cpp src/collision/robot2d.cpp src/collision/shapes3d.cpp src/collision/world3d.cpp
    src/planners/plan_cars.cpp src/planners/plan_drives.cpp src/planners/plan_integrators.cpp src/planners/plan_bodies.cpp
    src/planners/plan_arms.cpp
    "${CMAKE_CURRENT_BINARY_DIR}/generated/version.cpp")
  add_library(kinoplan::kinoplan ALIAS kinoplan)
  set_target_properties(kinoplan PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME kinoplan)
  target_compile_features(kinoplan PUBLIC cxx_std_20)
  target_include_directories(kinoplan PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  # Internal headers of the compiled part (src/collision/fcl_solids.hpp).
  target_include_directories(kinoplan PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  # Consumers of the installed library use the Eigen alignment it was built with (see
  # cmake/KinoplanProjectFlags.cmake): otherwise a Scenario built by the library and read by a
  # consumer compiled for another instruction set would have another layout.
  target_compile_definitions(kinoplan INTERFACE
    $<INSTALL_INTERFACE:EIGEN_MAX_ALIGN_BYTES=${KINOPLAN_EIGEN_ALIGN_BYTES}>
    $<INSTALL_INTERFACE:EIGEN_MAX_STATIC_ALIGN_BYTES=${KINOPLAN_EIGEN_ALIGN_BYTES}>)
  target_link_libraries(kinoplan
    PUBLIC Eigen3::Eigen
    PRIVATE SUNDIALS::cvode SUNDIALS::nvecserial SUNDIALS::sunlinsoldense SUNDIALS::sunmatrixdense
            fcl $<BUILD_INTERFACE:kinoplan_project_flags> $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)
  # Where builtin_scenario_directory() looks: the source tree's data/ (development), then the
  # installed share/kinoplan (see io/scenario.hpp).
  set_source_files_properties(src/io/scenario.cpp PROPERTIES COMPILE_DEFINITIONS
    "KINOPLAN_SOURCE_DATA_DIR=\"${CMAKE_CURRENT_SOURCE_DIR}/data\";KINOPLAN_INSTALL_DATA_DIR=\"${CMAKE_INSTALL_FULL_DATADIR}/kinoplan\"")
endif()

if(KINOPLAN_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests/cpp)
endif()
if(KINOPLAN_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(KINOPLAN_BUILD_PYTHON)
  add_subdirectory(python)
endif()

# ---- install and package config (not for the wheel, which ships only the extension) ----------
if(NOT SKBUILD)
  include(CMakePackageConfigHelpers)
  install(TARGETS kinoplan EXPORT kinoplanTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(DIRECTORY include/kinoplan DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(DIRECTORY data/scenarios DESTINATION ${CMAKE_INSTALL_DATADIR}/kinoplan)
  install(EXPORT kinoplanTargets NAMESPACE kinoplan:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/kinoplan)
  configure_package_config_file(cmake/kinoplanConfig.cmake.in
    "${CMAKE_CURRENT_BINARY_DIR}/kinoplanConfig.cmake"
    INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/kinoplan)
  write_basic_package_version_file("${CMAKE_CURRENT_BINARY_DIR}/kinoplanConfigVersion.cmake"
    COMPATIBILITY SameMinorVersion)
  install(FILES "${CMAKE_CURRENT_BINARY_DIR}/kinoplanConfig.cmake"
                "${CMAKE_CURRENT_BINARY_DIR}/kinoplanConfigVersion.cmake"
          DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/kinoplan)
endif()
