#pragma once

// Normal draws that are the same on every platform for a seed (the transform the sweeps use,
// engine/scenario/sweep_random.h): std::mt19937_64's output is fixed by the standard, what
// std::normal_distribution makes of it is not. One draw takes two outputs x₁, x₂:
//   u₁ = ((x₁ >> 11) + 1)·2⁻⁵³ ∈ (0, 1], u₂ = (x₂ >> 11)·2⁻⁵³ ∈ [0, 1),
//   value σ·√(−2 ln u₁)·cos(2π u₂), multiplied left to right as written.

#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>

namespace guk {

class NormalStream {
 public:
  explicit NormalStream(std::uint64_t seed) : engine_(seed) {}

  // One value of N(0, σ²); a σ of 0 still takes its two outputs, so that the draws of the other
  // components do not depend on it.
  double Draw(double sigma) {
    constexpr double kScale = 0x1.0p-53;
    const double u1 = static_cast<double>((engine_() >> 11) + 1) * kScale;
    const double u2 = static_cast<double>(engine_() >> 11) * kScale;
    return sigma * std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
  }

 private:
  std::mt19937_64 engine_;
};

}  // namespace guk
