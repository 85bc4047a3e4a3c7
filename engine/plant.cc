#include "engine/plant.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <utility>

#include "engine/guarantees.h"
#include "engine/model.h"

namespace guk {

RobotParams PlantParamsOf(const Scenario& scenario, int robot) {
  RobotParams params = scenario.robots[static_cast<std::size_t>(robot)].params;
  if (!scenario.plant) return params;
  const auto apply = [&params](const std::optional<double>& m, const std::optional<double>& inertia,
                               const std::optional<double>& d, const std::optional<double>& l) {
    params.m = m.value_or(params.m);
    params.inertia = inertia.value_or(params.inertia);
    params.d = d.value_or(params.d);
    params.l = l.value_or(params.l);
  };
  const PlantConfig& plant = *scenario.plant;
  apply(plant.m, plant.inertia, plant.d, plant.l);
  for (const PlantRobotOverride& entry : plant.robots) {
    if (entry.robot == robot) apply(entry.m, entry.inertia, entry.d, entry.l);
  }
  return params;
}

namespace {

// One set of the three force expressions with i bound to the node index.
ExpressionSet DisturbanceSet(const Scenario& scenario, int node, const ExprLimits& limits) {
  std::vector<NamedValue> params = scenario.formation.params;
  params.push_back({"i", static_cast<double>(node), "/disturbance/force"});
  ExpressionSet set(std::move(params), scenario.formation.lets, limits);
  for (int k = 0; k < 3; ++k) {
    set.Add(scenario.disturbance->force[k], scenario.disturbance->force_paths[k]);
  }
  return set;
}

bool IsZero(const ExpressionSet& set) {
  for (int k = 0; k < set.size(); ++k) {
    if (!set.IsConstant(k)) return false;
  }
  Jet out[3];
  ExpressionSet::Scratch scratch;
  set.Evaluate(0.0, out, scratch);
  return out[0].v == 0.0 && out[1].v == 0.0 && out[2].v == 0.0;
}

}  // namespace

std::shared_ptr<const Plant> BuildPlant(const Scenario& scenario, const ExprLimits& limits) {
  auto plant = std::make_shared<Plant>();
  bool neutral = true;
  for (int i = 0; i < scenario.nodes(); ++i) {
    plant->params.push_back(PlantParamsOf(scenario, i));
    const bool same = plant->params.back() == scenario.robots[static_cast<std::size_t>(i)].params;
    plant->same_as_model.push_back(same ? 1 : 0);
    neutral = neutral && same;
  }
  if (scenario.disturbance) {
    bool zero = true;
    for (int i = 0; i < scenario.nodes(); ++i) {
      plant->disturbance.push_back(DisturbanceSet(scenario, i, limits));
      zero = zero && IsZero(plant->disturbance.back());
    }
    if (zero) plant->disturbance.clear();
  }
  if (scenario.disturbance && scenario.disturbance->noise &&
      !scenario.disturbance->noise->neutral()) {
    plant->disturbance_noise = scenario.disturbance->noise;
  }
  plant->torque_limit = scenario.actuation.torque_limit;
  neutral =
      neutral && !plant->has_disturbance() && !plant->disturbance_noise && !plant->torque_limit;
  if (neutral) return nullptr;
  return plant;
}

std::vector<std::string> GuaranteesLost(const Scenario& scenario) {
  std::vector<std::string> lost;
  bool mismatch = false;
  for (int i = 0; i < scenario.nodes(); ++i) {
    mismatch = mismatch ||
               PlantParamsOf(scenario, i) != scenario.robots[static_cast<std::size_t>(i)].params;
  }
  if (mismatch) {
    lost.push_back(
        "plant differs from the model: Theorem 1 assumes the exact model, so its bound and the "
        "slowest root describe the controller's model, not these robots");
  }
  const auto& disturbance = scenario.disturbance;
  const bool forced =
      disturbance && (disturbance->force != std::array<std::string, 3>{"0", "0", "0"} ||
                      (disturbance->noise && !disturbance->noise->neutral()));
  if (forced) {
    lost.push_back(
        "disturbance: Theorem 1's e → 0 assumes no force besides the control; the error is "
        "driven by F_d and need not vanish");
  }
  if (scenario.sensing && scenario.sensing->delay > 0) {
    lost.push_back(
        "sensing.delay: Theorem 1 assumes each robot sees its neighbours' current state; with "
        "a delay of " +
        std::to_string(scenario.sensing->delay) +
        " control periods neither e → 0 nor its bound is guaranteed, and a long delay loses the "
        "formation");
  }
  if (scenario.sensing && (scenario.sensing->position != 0 || scenario.sensing->heading != 0 ||
                           scenario.sensing->velocity != 0)) {
    lost.push_back(
        "sensing.noise: Theorem 1's e → 0 assumes exact measurements; with noise the error "
        "settles to a noise floor instead of 0");
  }
  if (scenario.actuation.torque_limit) {
    lost.push_back(
        "torque_limit: Theorems 1 and 2 assume the force they ask for is applied; while a wheel "
        "is at its limit neither the formation's convergence nor the region's bound is "
        "guaranteed");
  }
  return lost;
}

PlantWorkspace::PlantWorkspace(const Model& model) {
  if (!model.plant) return;
  const Plant& plant = *model.plant;
  if (plant.has_disturbance()) {
    disturbance_scratch.resize(plant.disturbance.size());
    for (std::size_t i = 0; i < plant.disturbance.size(); ++i) {
      plant.disturbance[i].PrepareScratch(disturbance_scratch[i]);
    }
  }
  if (plant.has_disturbance() || plant.disturbance_noise) {
    disturbance_force.assign(static_cast<std::size_t>(model.dof), 0.0);
  }
  if (plant.disturbance_noise) {
    disturbance_noise.assign(static_cast<std::size_t>(model.dof), 0.0);
    disturbance_stream.emplace(plant.disturbance_noise->seed);
  }
  if (plant.torque_limit) {
    const auto wheels = static_cast<std::size_t>(2 * model.nodes);
    commanded.assign(wheels, 0.0);
    applied.assign(wheels, 0.0);
    modes.assign(wheels, 0);
    held.assign(wheels, 0);
  }
}

bool HoldsNoise(const Model& model) {
  return model.plant != nullptr && model.plant->disturbance_noise.has_value();
}

bool DrawHeldNoise(const Model& model, PlantWorkspace& pw) {
  if (!HoldsNoise(model)) return false;
  const std::array<double, 3>& sigma = model.plant->disturbance_noise->sigma;
  for (int i = 0; i < model.nodes; ++i) {
    for (int k = 0; k < 3; ++k) {
      pw.disturbance_noise[static_cast<std::size_t>(3 * i + k)] =
          pw.disturbance_stream->Draw(sigma[static_cast<std::size_t>(k)]);
    }
  }
  return true;
}

void CopyAppliedTorques(const PlantWorkspace& pw, Frame& frame) {
  for (std::size_t i = 0; i < frame.robots.size(); ++i) {
    RobotSample& r = frame.robots[i];
    r.ua_r = pw.applied[2 * i];
    r.ua_l = pw.applied[2 * i + 1];
    r.saturated = pw.modes[2 * i] != 0 || pw.modes[2 * i + 1] != 0;
  }
}

void SaturationSummary::Add(const Frame& frame) {
  if (frames_above.size() < frame.robots.size()) frames_above.resize(frame.robots.size(), 0);
  ++frames;
  for (std::size_t i = 0; i < frame.robots.size(); ++i) {
    const RobotSample& r = frame.robots[i];
    max_abs_applied = std::max({max_abs_applied, std::abs(r.ua_r), std::abs(r.ua_l)});
    if (r.saturated) ++frames_above[i];
  }
}

Vec3 PlantAcceleration(const RobotParams& p, const Heading& heading, const Vec3& force) {
  // M_p (ẍ, ÿ, θ̈) = (m d (c ẍ + s ÿ), J d/l θ̈, s ẍ − c ÿ) = G.
  const double along = force[0] / (p.m * p.d);
  const double across = force[2];
  return {heading.cos * along + heading.sin * across, heading.sin * along - heading.cos * across,
          force[1] * p.l / (p.inertia * p.d)};
}

namespace {

// F_d of every robot at t; it depends on t alone, so a repeated t is not recomputed.
void EvalDisturbance(const Plant& plant, double t, PlantWorkspace& pw) {
  if (pw.disturbance_t && *pw.disturbance_t == t) return;
  pw.disturbance_t = t;
  Jet out[3];
  for (std::size_t i = 0; i < plant.disturbance.size(); ++i) {
    plant.disturbance[i].Evaluate(t, out, pw.disturbance_scratch[i]);
    for (std::size_t k = 0; k < 3; ++k) pw.disturbance_force[3 * i + k] = out[k].v;
  }
}

}  // namespace

void CalcPlantAcceleration(const Model& model, const Plant& plant, double t, const double* q,
                           const double* q_dot, const WheelMode* held, PlantWorkspace& pw,
                           const double* accel_formation, const Vec3& region, const Vec3& leader,
                           double* qddot) {
  if (plant.has_disturbance()) EvalDisturbance(plant, t, pw);
  const bool noisy = plant.disturbance_noise.has_value();
  const bool wheels = model.actuation == Actuation::kWheels;
  const bool limited = wheels && plant.torque_limit.has_value();
  const double limit = plant.torque_limit.value_or(0.0);
  bool left_held = false;
  for (int i = 0; i < model.nodes; ++i) {
    const int at = 3 * i;
    const Vec3 free_accel = FreeAccelerationOf(q_dot + at);
    Vec3 correction;
    for (int k = 0; k < 3; ++k) correction[k] = accel_formation[at + k] + region[k] + leader[k];
    Vec3 disturbance_at = {0.0, 0.0, 0.0};
    const double* disturbance = nullptr;
    if (plant.has_disturbance() || noisy) {
      // F_d = the force's expressions at t plus the noise held over this control interval.
      for (int k = 0; k < 3; ++k) {
        disturbance_at[k] = noisy ? pw.disturbance_force[at + k] + pw.disturbance_noise[at + k]
                                  : pw.disturbance_force[at + k];
      }
      disturbance = disturbance_at.data();
    }
    const bool disturbed =
        disturbance != nullptr &&
        (disturbance[0] != 0.0 || disturbance[1] != 0.0 || disturbance[2] != 0.0);
    const Heading heading = Heading::Of(q[at + 2]);
    bool clamped = false;
    Vec3 force = {0.0, 0.0, 0.0};  // Fᶜ_applied
    if (limited) {
      // U = P⁺Fᶜ with Fᶜ = M aᶜ of the model; each wheel's total torque against the limit.
      const WheelTorques u = TorquesFromForce(
          ControlForce(model.robot_params[static_cast<std::size_t>(i)], heading, correction));
      const auto w = static_cast<std::size_t>(2 * i);
      pw.commanded[w] = u.right;
      pw.commanded[w + 1] = u.left;
      pw.modes[w] = ModeOf(u.right, limit);
      pw.modes[w + 1] = ModeOf(u.left, limit);
      const WheelMode right = held != nullptr ? held[w] : pw.modes[w];
      const WheelMode left = held != nullptr ? held[w + 1] : pw.modes[w + 1];
      if (held != nullptr) left_held = left_held || right != pw.modes[w] || left != pw.modes[w + 1];
      const double u_r = right != 0 ? right * limit : u.right;
      const double u_l = left != 0 ? left * limit : u.left;
      pw.applied[w] = u_r;
      pw.applied[w + 1] = u_l;
      if (right != 0 || left != 0) {
        clamped = true;
        force = {u_r + u_l, u_r - u_l, 0.0};  // P U
      }
    }
    const RobotParams& params = plant.params[static_cast<std::size_t>(i)];
    if (!clamped && plant.same_as_model[static_cast<std::size_t>(i)]) {
      // The model's own arithmetic (constraint_stack.cc CalcAcceleration).
      if (wheels) correction = RealizableCorrection(q[at + 2], correction);
      if (disturbed) {
        const Vec3 push =
            PlantAcceleration(params, heading, {disturbance[0], disturbance[1], disturbance[2]});
        for (int k = 0; k < 3; ++k) correction[k] += push[k];
      }
      for (int k = 0; k < 3; ++k) qddot[at + k] = free_accel[k] + correction[k];
      continue;
    }
    if (!clamped) {
      force = ControlForce(model.robot_params[static_cast<std::size_t>(i)], heading, correction);
      if (wheels) force[2] = 0.0;  // P P⁺ Fᶜ: no wheel makes the lateral force
    }
    if (disturbed) {
      for (int k = 0; k < 3; ++k) force[k] += disturbance[k];
    }
    const Vec3 accel = PlantAcceleration(params, heading, force);
    for (int k = 0; k < 3; ++k) qddot[at + k] = free_accel[k] + accel[k];
  }
  if (held != nullptr) pw.left_held = pw.left_held || left_held;
}

}  // namespace guk
