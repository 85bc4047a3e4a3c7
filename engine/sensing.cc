#include "engine/sensing.h"

#include <algorithm>

#include "engine/constraint_stack.h"
#include "engine/model.h"
#include "engine/robot.h"
#include "engine/workspace.h"

namespace guk {

std::shared_ptr<const Sensing> BuildSensing(const Scenario& scenario) {
  if (!scenario.sensing || scenario.sensing->neutral()) return nullptr;
  const SensingConfig& config = *scenario.sensing;
  auto sensing = std::make_shared<Sensing>();
  sensing->sigma = {config.position, config.position, config.heading,
                    config.velocity, config.velocity, config.velocity};
  sensing->seed = config.seed;
  sensing->delay = config.delay;
  sensing->noisy = config.position != 0 || config.heading != 0 || config.velocity != 0;
  return sensing;
}

SensingWorkspace::SensingWorkspace(const Sensing* sensing, int dof) {
  if (sensing == nullptr) return;
  const auto state = static_cast<std::size_t>(2 * dof);
  noise.assign(state, 0.0);
  own.assign(state, 0.0);
  if (sensing->noisy) stream.emplace(sensing->seed);
  if (sensing->delay > 0) {
    history.assign(state * static_cast<std::size_t>(sensing->delay + 1), 0.0);
    neighbours.assign(state, 0.0);
    zeta_hat.assign(static_cast<std::size_t>(dof), 0.0);
    scratch_hat.assign(static_cast<std::size_t>(dof), 0.0);
  }
}

bool SampleSensing(const Model& model, SensingWorkspace& sw, const double* x) {
  if (!model.sensing) return false;
  const Sensing& sensing = *model.sensing;
  const int dof = model.dof;
  if (sensing.noisy) {
    for (int i = 0; i < model.nodes; ++i) {
      for (int c = 0; c < 6; ++c) {
        // Component c of robot i: q rows first (x, y, θ), then q̇ rows.
        const int at = c < 3 ? 3 * i + c : dof + 3 * i + (c - 3);
        sw.noise[static_cast<std::size_t>(at)] =
            sw.stream->Draw(sensing.sigma[static_cast<std::size_t>(c)]);
      }
    }
  }
  if (sensing.delay > 0) {
    const auto state = static_cast<std::size_t>(2 * dof);
    const auto rows = static_cast<long>(sensing.delay + 1);
    double* row = sw.history.data() + static_cast<std::size_t>(sw.instants % rows) * state;
    for (std::size_t k = 0; k < state; ++k) row[k] = x[k] + sw.noise[k];
    // y(t_{k−d}), or y(t_0) while k < d.
    const long from = std::max(0L, sw.instants - sensing.delay);
    const double* held = sw.history.data() + static_cast<std::size_t>(from % rows) * state;
    std::copy(held, held + state, sw.neighbours.begin());
  }
  ++sw.instants;
  return true;
}

namespace {

// aᶜᵉ of (30) with robot i's own ζᵢ, (ḧ + ζ − a)ᵢ from `own` and every other robot's from
// `others` (the d ≥ 1 view): the sums Σⱼ and Σⱼ ηⱼ ζⱼ are taken over `others` with robot i's
// term replaced by its own.
void CalcDelayedFormationCorrection(const Model& model, const Controls& controls, const double* own,
                                    const double* others, Workspace& ws) {
  const int dof = model.dof;
  const double alpha = controls.gains.alpha;
  const double beta = controls.gains.beta;
  const double inv_nodes = 1.0 / model.nodes;
  const double* eta = model.graph.eta.data();
  SensingWorkspace& sw = ws.sensing;
  Vec3 mean_hat = {0, 0, 0};
  Vec3 eta_zeta_hat = {0, 0, 0};
  for (int j = 0; j < model.nodes; ++j) {
    const Vec3 free_own = FreeAccelerationOf(own + dof + 3 * j);
    const Vec3 free_hat = FreeAccelerationOf(others + dof + 3 * j);
    for (int k = 0; k < 3; ++k) {
      const int idx = 3 * j + k;
      const double zeta_own =
          -alpha * (own[dof + idx] - ws.h_dot[idx]) - beta * (own[idx] - ws.h[idx]);
      const double zeta_hat =
          -alpha * (others[dof + idx] - ws.h_dot[idx]) - beta * (others[idx] - ws.h[idx]);
      ws.zeta[idx] = zeta_own;
      ws.scratch[idx] = ws.h_ddot[idx] + zeta_own - free_own[k];
      sw.zeta_hat[idx] = zeta_hat;
      sw.scratch_hat[idx] = ws.h_ddot[idx] + zeta_hat - free_hat[k];
      mean_hat[k] += sw.scratch_hat[idx];
      eta_zeta_hat[k] += eta[j] * zeta_hat;
    }
  }
  for (int i = 0; i < model.nodes; ++i) {
    const int at = 3 * i;
    for (int k = 0; k < 3; ++k) {
      double laplacian_zeta = 0.0;
      for (const GraphEntry& entry : model.graph.in_edges[i]) {
        laplacian_zeta += entry.weight * (ws.zeta[at + k] - sw.zeta_hat[3 * entry.node + k]);
      }
      const double mean = mean_hat[k] - sw.scratch_hat[at + k] + ws.scratch[at + k];
      const double eta_zeta =
          eta_zeta_hat[k] - eta[i] * sw.zeta_hat[at + k] + eta[i] * ws.zeta[at + k];
      ws.accel_formation[at + k] =
          ws.scratch[at + k] - mean * inv_nodes + laplacian_zeta - eta_zeta * inv_nodes;
    }
  }
}

}  // namespace

void CalcSensedCorrections(const Model& model, const Controls& controls, bool region_active,
                           const double* q, const double* q_dot, Workspace& ws) {
  const int dof = model.dof;
  SensingWorkspace& sw = ws.sensing;
  for (int k = 0; k < dof; ++k) {
    sw.own[k] = q[k] + sw.noise[k];
    sw.own[dof + k] = q_dot[k] + sw.noise[dof + k];
  }
  const double* own_q = sw.own.data();
  const double* own_q_dot = own_q + dof;
  if (model.sensing->delay > 0) {
    CalcDelayedFormationCorrection(model, controls, own_q, sw.neighbours.data(), ws);
  } else {
    CalcFormationCorrection(model, controls, own_q, own_q_dot, ws);
  }
  CalcRegionCorrection(model, controls, region_active, own_q, own_q_dot, ws);
  CalcLeaderCorrection(model, controls, region_active, own_q, own_q_dot, ws);
}

}  // namespace guk
