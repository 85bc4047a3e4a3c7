#pragma once

// What the controller sees (DESIGN §2 "Non-ideal robots", the scenario's `sensing`). At each
// control instant t_k every robot's state is measured with Gaussian noise,
//   yⱼ(t_k) = (qⱼ, q̇ⱼ)(t_k) + nⱼ,ₖ,
// with nⱼ,ₖ drawn then and held over [t_k, t_{k+1}). Over that interval robot i's control is
// evaluated from
//   its own state: (qᵢ, q̇ᵢ)(t) + nᵢ,ₖ, the current state plus the held noise;
//   a neighbour's: yⱼ(t_{k−d}) held (t_{max(k−d, 0)}), or with d = 0 (qⱼ, q̇ⱼ)(t) + nⱼ,ₖ.
// The formation level (30) takes these per robot: ζ and ḧ + ζ − a of robot i from its own view,
// those of every other robot (in the Laplacian and the two rank-one sums) from the neighbours'
// view. The region (50) and leader levels, common motions, are evaluated once from the own
// views of all robots. The plant moves by the true state (engine/plant.h), and the frames
// record the true state and formation error.
//
// The noise is one std::mt19937_64 stream seeded with `sensing.noise.seed`, normal draws by
// engine/noise.h, in the order control instant, robot, component (x, y, θ, ẋ, ẏ, θ̇).

#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "engine/noise.h"
#include "engine/scenario_config.h"

namespace guk {

struct Model;
struct Controls;
struct Workspace;

struct Sensing {
  std::vector<double> sigma;  // per component of one robot's (q, q̇): 6 entries
  std::uint64_t seed = 0;
  long delay = 0;  // d, control periods
  bool noisy = false;
};

// The sensing of a scenario, or nullptr when it is exact: no key, or σ = 0 and d = 0.
std::shared_ptr<const Sensing> BuildSensing(const Scenario& scenario);

struct SensingWorkspace {
  SensingWorkspace(const Sensing* sensing, int dof);

  std::optional<NormalStream> stream;
  std::vector<double> noise;       // nᵢ,ₖ held over the current control interval (2·dof)
  std::vector<double> history;     // y(t_k), …, y(t_{k−d}) as a ring of d + 1 rows of 2·dof
  long instants = 0;               // control instants measured so far
  std::vector<double> neighbours;  // yⱼ(t_{k−d}) held (2·dof), d ≥ 1
  std::vector<double> own;         // (q, q̇)(t) + n at the current evaluation (2·dof)
  std::vector<double> zeta_hat, scratch_hat;  // ζ and ḧ + ζ − a from the neighbours' view
};

// At a control instant with state x = (q, q̇): draws the noise held until the next one and
// measures y. False, doing nothing, when the sensing is exact.
bool SampleSensing(const Model& model, SensingWorkspace& sw, const double* x);

// aᶜᵉ, aᶜⁱ and aᴸ into ws from the sensed states (the own and neighbours' views above).
void CalcSensedCorrections(const Model& model, const Controls& controls, bool region_active,
                           const double* q, const double* q_dot, Workspace& ws);

}  // namespace guk
