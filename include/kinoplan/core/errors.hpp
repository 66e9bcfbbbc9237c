#pragma once
/// \file errors.hpp
/// Argument validation shared by every public entry point.
///
/// Every public function validates its input and throws `kinoplan::invalid_argument` (derived from
/// `std::invalid_argument`, so Python sees `ValueError`) with a message of the form
/// `"<where>: <argument> <reason>"`, e.g. `"simulate: step must be positive and finite, got -0.1"`.

#include <Eigen/Core>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>

namespace kinoplan {

/// The one exception type for bad input. Derives from std::invalid_argument.
class invalid_argument : public std::invalid_argument {
public:
  using std::invalid_argument::invalid_argument;
};

/// A zero vector of n entries, for fixed-size and dynamic Eigen vectors alike (the one-argument
/// constructor of a fixed-size 1-vector would set its value, not its size).
template <class Vector>
Vector zero_vector(Eigen::Index n) {
  if constexpr (Vector::SizeAtCompileTime == Eigen::Dynamic) {
    return Vector::Zero(n);
  } else {
    return Vector::Zero();
  }
}

namespace check {

/// Builds "<where>: <what>" and throws kinoplan::invalid_argument.
[[noreturn]] inline void fail(std::string_view where, const std::string& what) {
  std::string message(where);
  message += ": ";
  message += what;
  throw invalid_argument(message);
}

inline std::string format_number(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

/// Throws unless `value` is finite.
inline void finite(double value, std::string_view where, std::string_view name) {
  if (!std::isfinite(value))
    fail(where, std::string(name) + " must be finite, got " + format_number(value));
}

/// Throws unless `value` is finite and strictly positive.
inline void positive(double value, std::string_view where, std::string_view name) {
  if (!std::isfinite(value) || !(value > 0.0))
    fail(where, std::string(name) + " must be positive and finite, got " + format_number(value));
}

/// Throws unless `value` is finite and not negative.
inline void non_negative(double value, std::string_view where, std::string_view name) {
  if (!std::isfinite(value) || value < 0.0)
    fail(where, std::string(name) + " must be non-negative and finite, got " + format_number(value));
}

/// Throws unless the vector or matrix has only finite entries.
template <class Derived>
void finite(const Eigen::DenseBase<Derived>& values, std::string_view where, std::string_view name) {
  for (Eigen::Index i = 0; i < values.size(); ++i) {
    const double v = values.derived().coeff(i);
    if (!std::isfinite(v))
      fail(where, std::string(name) + " must be finite, entry " + std::to_string(i) + " is " +
                      format_number(v));
  }
}

/// Throws unless `got == expected`.
inline void dimension(Eigen::Index got, Eigen::Index expected, std::string_view where,
                      std::string_view name) {
  if (got != expected)
    fail(where, std::string(name) + " has dimension " + std::to_string(got) + ", expected " +
                    std::to_string(expected));
}

}  // namespace check
}  // namespace kinoplan
