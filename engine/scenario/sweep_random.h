#pragma once

// The random numbers of a Monte Carlo sweep, the same on every platform for a seed: the
// standard fixes std::mt19937_64's output bit for bit, but not what std::uniform_real_distribution
// or std::normal_distribution make of it, so the transforms are written here.
//   uniform [a, b]: u = (x >> 11) · 2⁻⁵³ ∈ [0, 1), value a + (b − a)·u (exact IEEE arithmetic);
//   normal [μ, σ]: Box–Muller from two draws, u₁ = ((x₁ >> 11) + 1)·2⁻⁵³ ∈ (0, 1],
//   u₂ = (x₂ >> 11)·2⁻⁵³, value μ + σ·√(−2 ln u₁)·cos(2π u₂) (std::log and std::cos: the last
//   bit can differ between C libraries; the sweep's stored points are what every node runs).

#include <cstdint>
#include <random>

namespace guk {

enum class Distribution { kUniform, kNormal };

struct ParameterDistribution {
  Distribution kind = Distribution::kUniform;
  double a = 0;  // uniform: lower end; normal: μ
  double b = 0;  // uniform: upper end; normal: σ
};

// The largest |z| Box–Muller gives: √(−2 ln 2⁻⁵³) = 8.5716743…, rounded up, so that a normal
// draw lies within |μ| + σ · kMaxStandardNormalDraw.
inline constexpr double kMaxStandardNormalDraw = 8.5717;

class SweepRandom {
 public:
  explicit SweepRandom(std::uint64_t seed) : engine_(seed) {}

  // One value of the distribution: one draw for uniform, two for normal.
  double Draw(const ParameterDistribution& distribution);

 private:
  double Unit();          // [0, 1)
  double UnitOpenZero();  // (0, 1]
  std::mt19937_64 engine_;
};

}  // namespace guk
