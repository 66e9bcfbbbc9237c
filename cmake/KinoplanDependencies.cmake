# Dependencies of kinoplan, found once here. See README "Dependencies" for why each is needed.
include(GNUInstallDirs)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(SUNDIALS 6 REQUIRED COMPONENTS cvode nvecserial sunlinsoldense sunmatrixdense)
# Collision checking (src/collision): FCL 0.7 with libccd, linked privately (no FCL type in our headers).
find_package(fcl 0.7 REQUIRED)
# Scenario files (src/io): nlohmann-json, header-only, used inside src/ only.
find_package(nlohmann_json 3 REQUIRED)

if(KINOPLAN_BUILD_BENCH OR KINOPLAN_BUILD_TESTS)
  # The bench compares with OMPL and the curve tests check against it. OMPL 1.5 has no imported target: wrap its variables, with SYSTEM includes so that its headers
  # do not trip -Wpedantic.
  find_package(ompl REQUIRED)
  if(NOT TARGET kinoplan_ompl)
    add_library(kinoplan_ompl INTERFACE)
    target_include_directories(kinoplan_ompl SYSTEM INTERFACE ${OMPL_INCLUDE_DIRS})
    target_link_libraries(kinoplan_ompl INTERFACE ${OMPL_LIBRARIES})
  endif()
endif()

if(KINOPLAN_BUILD_TESTS)
  find_package(Catch2 2 REQUIRED)
  include(Catch)
endif()
