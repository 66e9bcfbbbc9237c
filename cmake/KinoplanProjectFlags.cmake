# Compile flags for kinoplan's own targets (tests, benchmarks, the Python module, the static
# library). Never propagated to consumers of the installed package, who choose their own.
include(CheckCXXCompilerFlag)

add_library(kinoplan_project_flags INTERFACE)
target_compile_options(kinoplan_project_flags INTERFACE -Wall -Wextra -Wpedantic)

# kinoplan is built from source on the machine that runs it (scripts/build, pip install .), so by
# default it uses every instruction the machine has. FMA alone roughly halves the cost of the
# inline sin/cos in the models' dynamics (core/trig.hpp). Turn this off to build a portable wheel.
option(KINOPLAN_NATIVE_ARCH "Compile kinoplan's own targets with -march=native" ON)
if(KINOPLAN_NATIVE_ARCH)
  check_cxx_compiler_flag(-march=native KINOPLAN_HAS_MARCH_NATIVE)
  if(KINOPLAN_HAS_MARCH_NATIVE)
    # AVX-512 is left out: Eigen 3.4's 8-wide packets buy nothing for the small fixed-size states
    # here and make GCC 12 emit floods of false -Wmaybe-uninitialized warnings.
    target_compile_options(kinoplan_project_flags INTERFACE -march=native -mno-avx512f)
    if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_GREATER_EQUAL 12)
      # With AVX, GCC >= 12 reports Eigen's unreachable 4-wide packet loads, stores and copies on
      # 2- and 3-vectors as out of bounds (GCC PR 106247, Eigen issue 2506). The sanitizer build of the
      # tests (scripts/test) is compiled without KINOPLAN_NATIVE_ARCH, keeps both warnings on, and
      # so still checks the same code for real out-of-bounds accesses.
      set(_kinoplan_false_positives -Wno-array-bounds -Wno-stringop-overflow -Wno-stringop-overread)
      target_compile_options(kinoplan_project_flags INTERFACE ${_kinoplan_false_positives})
      # A build linked with LTO (CMAKE_INTERPROCEDURAL_OPTIMIZATION) emits these warnings again.
      target_link_options(kinoplan_project_flags INTERFACE ${_kinoplan_false_positives})
    endif()
  else()
    message(STATUS "kinoplan: the compiler does not accept -march=native; building for the default target")
  endif()
endif()

# Eigen's alignment of fixed-size types (and so the layout of every struct holding one, e.g. a
# Scenario) depends on the instruction set: 32 bytes with AVX, 16 without. An installed kinoplan
# tells its consumers the alignment it was built with (EIGEN_MAX_ALIGN_BYTES and
# EIGEN_MAX_STATIC_ALIGN_BYTES, see the root
# CMakeLists), so that a consumer compiled without -march=native agrees with the library.
include(CheckCXXSourceCompiles)
set(CMAKE_REQUIRED_FLAGS "")
if(KINOPLAN_NATIVE_ARCH AND KINOPLAN_HAS_MARCH_NATIVE)
  set(CMAKE_REQUIRED_FLAGS "-march=native -mno-avx512f")
endif()
check_cxx_source_compiles("#ifndef __AVX__\n#error no AVX\n#endif\nint main() { return 0; }" KINOPLAN_BUILT_WITH_AVX)
unset(CMAKE_REQUIRED_FLAGS)
if(KINOPLAN_BUILT_WITH_AVX)
  set(KINOPLAN_EIGEN_ALIGN_BYTES 32)
else()
  set(KINOPLAN_EIGEN_ALIGN_BYTES 16)
endif()
