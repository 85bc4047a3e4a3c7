#include "engine/scenario/sweep_random.h"

#include <cmath>
#include <numbers>

namespace guk {

namespace {
constexpr double kTwoToMinus53 = 1.0 / 9007199254740992.0;  // 2⁻⁵³
}  // namespace

double SweepRandom::Unit() { return static_cast<double>(engine_() >> 11) * kTwoToMinus53; }

double SweepRandom::UnitOpenZero() {
  return static_cast<double>((engine_() >> 11) + 1) * kTwoToMinus53;
}

double SweepRandom::Draw(const ParameterDistribution& d) {
  if (d.kind == Distribution::kUniform) return d.a + (d.b - d.a) * Unit();
  const double u1 = UnitOpenZero();  // never 0: log(0) would be −∞
  const double u2 = Unit();
  return d.a + d.b * std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

}  // namespace guk
