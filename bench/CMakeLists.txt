# kinoplan-bench: side-by-side benchmarks against OMPL on the same problems.
add_executable(kinoplan-bench main.cpp integrate.cpp curves.cpp collision.cpp)
target_link_libraries(kinoplan-bench PRIVATE kinoplan kinoplan_ompl kinoplan_project_flags)
# collision.cpp's baseline calls FCL directly.
target_link_libraries(kinoplan-bench PRIVATE fcl)
if(SKBUILD)
  # Installed with the Python package as a console command.
  install(TARGETS kinoplan-bench DESTINATION "${SKBUILD_SCRIPTS_DIR}")
else()
  install(TARGETS kinoplan-bench DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
