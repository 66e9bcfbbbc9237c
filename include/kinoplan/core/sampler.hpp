#pragma once
/// \file sampler.hpp
/// Dense sample sequences over a state space (Section 14.3.1 "Sampling theory", Section 5.2):
/// a seeded uniform random sequence and the low-dispersion deterministic Halton sequence.
///
/// Real coordinates must have finite bounds; angles are sampled over (-pi, pi]; a quaternion block
/// is sampled uniformly over SO(3) from three uniform numbers (Shoemake's method, "Uniform random
/// rotations", Graphics Gems III, 1992).

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstdint>
#include <random>

#include "kinoplan/core/errors.hpp"
#include "kinoplan/core/topology.hpp"

namespace kinoplan {
namespace detail {

inline void require_bounded(const Topology& topology, const char* where) {
  for (int i = 0; i < topology.dim(); ++i)
    if (topology.kind(i) == CoordinateKind::real &&
        !(std::isfinite(topology.lower(i)) && std::isfinite(topology.upper(i))))
      check::fail(where, "coordinate " + std::to_string(i) +
                             " is unbounded; sampling needs finite bounds");
}

/// Maps a point of the unit cube [0,1)^n (one number per coordinate, three used per quaternion
/// block, the fourth ignored) to the state space.
template <class State, class Unit>
State map_unit_cube(const Topology& topology, const Unit& unit) {
  State x = zero_vector<State>(topology.dim());
  for (int i = 0; i < topology.dim(); ++i) {
    switch (topology.kind(i)) {
      case CoordinateKind::real:
        x(i) = topology.lower(i) + unit[i] * (topology.upper(i) - topology.lower(i));
        break;
      case CoordinateKind::angle:
        x(i) = wrap_angle(-pi + unit[i] * 2.0 * pi);
        break;
      case CoordinateKind::quaternion: {
        // Shoemake: q = (sqrt(1-u1) sin 2pi u2, sqrt(1-u1) cos 2pi u2, sqrt(u1) sin 2pi u3,
        // sqrt(u1) cos 2pi u3) is uniform on S^3, hence on SO(3).
        const double u1 = unit[i], u2 = unit[i + 1], u3 = unit[i + 2];
        const double a = std::sqrt(1.0 - u1), b = std::sqrt(u1);
        x(i) = a * std::sin(2 * pi * u2);
        x(i + 1) = a * std::cos(2 * pi * u2);
        x(i + 2) = b * std::sin(2 * pi * u3);
        x(i + 3) = b * std::cos(2 * pi * u3);
        i += 3;
        break;
      }
    }
  }
  return x;
}

inline constexpr std::array<int, 32> first_primes = {2,  3,  5,  7,  11, 13, 17, 19, 23,  29, 31,
                                                     37, 41, 43, 47, 53, 59, 61, 67, 71,  73, 79,
                                                     83, 89, 97, 101, 103, 107, 109, 113, 127, 131};

}  // namespace detail

/// Uniform random states from a seeded 64-bit Mersenne Twister. The mapping from random bits to
/// doubles is written out (not std::uniform_real_distribution) so that a seed gives the same
/// sequence with every standard library.
template <class State>
class RandomSampler {
public:
  RandomSampler(Topology topology, std::uint64_t seed) : topology_(std::move(topology)), rng_(seed) {
    detail::require_bounded(topology_, "RandomSampler");
  }

  /// A uniform number in [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(rng_() >> 11) * 0x1.0p-53; }

  State sample() {
    std::array<double, 64> unit{};
    if (topology_.dim() > 64) check::fail("RandomSampler", "dimension above 64 is not supported");
    for (int i = 0; i < topology_.dim(); ++i) unit[static_cast<std::size_t>(i)] = uniform();
    return detail::map_unit_cube<State>(topology_, unit);
  }

private:
  Topology topology_;
  std::mt19937_64 rng_;
};

/// The Halton sequence (radical inverses in the first n primes, Section 5.2.3): deterministic,
/// dense, with low discrepancy and dispersion. `sample()` returns element `index()` and advances.
template <class State>
class HaltonSampler {
public:
  explicit HaltonSampler(Topology topology, std::uint64_t start_index = 1)
      : topology_(std::move(topology)), index_(start_index) {
    detail::require_bounded(topology_, "HaltonSampler");
    if (topology_.dim() > static_cast<int>(detail::first_primes.size()))
      check::fail("HaltonSampler", "dimension " + std::to_string(topology_.dim()) +
                                       " exceeds the 32 supported bases");
  }

  /// Radical inverse of `index` in base `base`: the digits of index mirrored about the point.
  static double radical_inverse(std::uint64_t index, int base) {
    double result = 0.0, scale = 1.0 / base;
    while (index > 0) {
      result += static_cast<double>(index % static_cast<std::uint64_t>(base)) * scale;
      index /= static_cast<std::uint64_t>(base);
      scale /= base;
    }
    return result;
  }

  State sample() {
    std::array<double, 32> unit{};
    for (int i = 0; i < topology_.dim(); ++i)
      unit[static_cast<std::size_t>(i)] =
          radical_inverse(index_, detail::first_primes[static_cast<std::size_t>(i)]);
    ++index_;
    return detail::map_unit_cube<State>(topology_, unit);
  }

  std::uint64_t index() const { return index_; }

private:
  Topology topology_;
  std::uint64_t index_;
};

}  // namespace kinoplan
