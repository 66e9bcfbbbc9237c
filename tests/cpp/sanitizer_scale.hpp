#pragma once
// The long loops of random queries (Dubins, Reeds-Shepp: 10^6 each in a Release build) run a
// tenth of their queries in the sanitizer build (scripts/test; KINOPLAN_SANITIZED_TESTS is set by
// tests/cpp/CMakeLists.txt): 10^5 queries still exercise every code path for memory and
// undefined-behaviour errors, and the mathematics is checked on the full count in the Release
// build. (Under ASan+UBSan at -Og these two loops took 52 s and 23 s of a CI run near its
// 30-minute budget.) The rarest Reeds-Shepp word is chosen about 1200 times in 10^6 queries, so
// the coverage checks hold on 10^5 too.
namespace test_scale {
#ifdef KINOPLAN_SANITIZED_TESTS
inline constexpr int query_divisor = 10;
#else
inline constexpr int query_divisor = 1;
#endif
}  // namespace test_scale
