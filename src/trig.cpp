// Out-of-line libm fallbacks of core/trig.hpp, kept out of the headers so that they can be
// declared [[gnu::const]] there.
#include "kinoplan/core/trig.hpp"

#include <cmath>

namespace kinoplan::math::detail {

double libm_sin(double x) { return std::sin(x); }
double libm_cos(double x) { return std::cos(x); }

}  // namespace kinoplan::math::detail
