#pragma once

// The scenario keys that make the robots differ from the controller's model (DESIGN §2
// "Non-ideal robots"): `plant`, `disturbance`, `sensing` and `actuation`. Each is optional and
// neutral when absent; engine/plant.h is what the numerics make of them.

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace guk {

// One `plant.robots` entry: the keys given override `plant.params` for that robot.
struct PlantRobotOverride {
  int robot = 0;
  std::optional<double> m, inertia, d, l;

  friend bool operator==(const PlantRobotOverride&, const PlantRobotOverride&) = default;
};

// The robots as they move: q̈ = M_p⁻¹(F_p + Fᶜ_applied + F_d). A key not given takes that
// robot's own model value (robots.params with its robots.initial overrides).
struct PlantConfig {
  std::optional<double> m, inertia, d, l;  // plant.params
  std::vector<PlantRobotOverride> robots;  // plant.robots

  friend bool operator==(const PlantConfig&, const PlantConfig&) = default;
};

// A generalized force F_d in the rows of eq. (1) (M q̈ = F + Fᶜ + F_d) on every robot, the
// leader included: three expressions of t, the node index i (leader 0), params and lets.
// Gaussian noise drawn at each control instant and held until the next, one value per robot
// and component, from a std::mt19937_64 seeded with `seed` (engine/noise.h).
struct NoiseConfig {
  std::array<double, 3> sigma = {0, 0, 0};
  std::uint64_t seed = 0;

  bool neutral() const { return sigma[0] == 0 && sigma[1] == 0 && sigma[2] == 0; }
  friend bool operator==(const NoiseConfig&, const NoiseConfig&) = default;
};

struct DisturbanceConfig {
  std::array<std::string, 3> force = {"0", "0", "0"};
  std::optional<NoiseConfig> noise;  // added to the force, per component
  std::array<std::string, 3> force_paths = {"/disturbance/force/0", "/disturbance/force/1",
                                            "/disturbance/force/2"};

  friend bool operator==(const DisturbanceConfig& a, const DisturbanceConfig& b) {
    return a.force == b.force && a.noise == b.noise;
  }
};

// What the controller sees (engine/sensing.h): each robot's q, q̇ plus Gaussian noise drawn at
// each control instant and held until the next (σ `position` on x and y, `heading` on θ,
// `velocity` on ẋ, ẏ and θ̇), from its own std::mt19937_64 seeded with `seed`; its
// neighbours' measured state `delay` control periods old.
struct SensingConfig {
  double position = 0, heading = 0, velocity = 0;
  std::uint64_t seed = 0;
  long delay = 0;

  bool neutral() const { return position == 0 && heading == 0 && velocity == 0 && delay == 0; }
  friend bool operator==(const SensingConfig&, const SensingConfig&) = default;
};

struct ActuationConfig {
  // |u_r|, |u_l| ≤ torque_limit for each wheel's total torque (wheels actuation only).
  std::optional<double> torque_limit;

  friend bool operator==(const ActuationConfig&, const ActuationConfig&) = default;
};

}  // namespace guk
