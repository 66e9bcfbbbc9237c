#pragma once
// The reference answer for the checkers' valid_prefix (test_validity.cpp, test_world3d.cpp):
// is_valid on the first state, then segment_valid on each segment in turn.
#include <cstddef>
#include <vector>

namespace prefix_reference {

// The largest k such that path[0..k] passes segment by segment; -1 when path[0] is invalid.
template <class Checker, class State>
int expected_prefix(const Checker& checker, const std::vector<State>& path) {
  if (!checker.is_valid(path[0])) return -1;
  for (std::size_t k = 1; k < path.size(); ++k)
    if (!checker.segment_valid(path[k - 1], path[k])) return static_cast<int>(k) - 1;
  return static_cast<int>(path.size()) - 1;
}

// expected_prefix, counting the outcome (whole path, cut, invalid start).
template <class Checker, class State>
int expected_and_count(const Checker& checker, const std::vector<State>& path, int& full, int& cut, int& invalid_start) {
  const int n = static_cast<int>(path.size()) - 1;
  const int expected = expected_prefix(checker, path);
  (expected == n ? full : expected < 0 ? invalid_start : cut)++;
  return expected;
}

}  // namespace prefix_reference
