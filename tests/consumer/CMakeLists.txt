# An outside project that uses an installed kinoplan: proves the package config works.
cmake_minimum_required(VERSION 3.20)
project(kinoplan_consumer LANGUAGES CXX)
find_package(kinoplan CONFIG REQUIRED)
add_executable(kinoplan_consumer main.cpp)
target_link_libraries(kinoplan_consumer PRIVATE kinoplan::kinoplan)
