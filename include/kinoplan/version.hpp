#pragma once
/// \file version.hpp
#include <string>

namespace kinoplan {
/// The library version, "major.minor.patch" (set by CMake from the project version).
std::string version();
}  // namespace kinoplan
