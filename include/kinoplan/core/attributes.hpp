#pragma once
/// \file attributes.hpp
/// Compiler attributes used on hot paths.

/// Forces inlining of a function called in the innermost loops (a model's f, an integrator's
/// step). GCC declines to inline an f with two sincos and a branch, and then can neither hoist
/// the parts that depend only on the held action (tan u_phi of the car) nor overlap consecutive
/// Runge-Kutta stages: `kinoplan-bench integrate` measures the difference.
#if defined(__GNUC__) || defined(__clang__)
#define KINOPLAN_ALWAYS_INLINE [[gnu::always_inline]] inline
#else
#define KINOPLAN_ALWAYS_INLINE inline
#endif
