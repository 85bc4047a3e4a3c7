#include "engine/constraint_stack.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <numbers>

#include "engine/robot.h"

namespace guk {

Workspace::Workspace(const Model& model)
    : h(model.dof, 0.0),
      h_dot(model.dof, 0.0),
      h_ddot(model.dof, 0.0),
      zeta(model.dof, 0.0),
      scratch(model.dof, 0.0),
      accel_formation(model.dof, 0.0),
      qddot(model.dof, 0.0),
      plant(model),
      sensing(model.sensing.get(), model.dof) {
  model.references.PrepareScratch(reference_scratch);  // so that no evaluation allocates
}

void EvalReferences(const Model& model, double t, Workspace& ws) {
  // Bit for bit the same t (0 and −0 differ in sin): the same references.
  if (ws.references_t &&
      std::bit_cast<std::uint64_t>(*ws.references_t) == std::bit_cast<std::uint64_t>(t)) {
    return;
  }
  ws.references_t = t;
  Jet leader[3];
  model.references.Evaluate(t, ws.reference_scratch, ws.h.data() + 3, ws.h_dot.data() + 3,
                            ws.h_ddot.data() + 3, leader);
  if (model.leader_mode == LeaderMode::kReference) {
    for (int k = 0; k < 3; ++k) {
      ws.leader_ref[k] = leader[k].v;
      ws.leader_ref_dot[k] = leader[k].d;
      ws.leader_ref_ddot[k] = leader[k].dd;
    }
  }
}

void CalcFreeAcceleration(const Model& model, const double* q_dot, double* free_accel) {
  for (int i = 0; i < model.nodes; ++i) {
    const Vec3 a = FreeAccelerationOf(q_dot + 3 * i);
    for (int k = 0; k < 3; ++k) free_accel[3 * i + k] = a[k];
  }
}

void CalcFormationCorrection(const Model& model, const Controls& controls, const double* q,
                             const double* q_dot, Workspace& ws) {
  const double alpha = controls.gains.alpha;
  const double beta = controls.gains.beta;
  const double inv_nodes = 1.0 / model.nodes;
  const double* h = ws.h.data();
  const double* h_dot = ws.h_dot.data();
  const double* h_ddot = ws.h_ddot.data();
  const double* eta = model.graph.eta.data();
  double* zeta = ws.zeta.data();
  double* scratch = ws.scratch.data();

  // ζ (26), ḧ + ζ − a, and the sums that the rank-one terms need: each of x, y, θ in a sum of
  // its own, added in robot order (held in registers, not in an array the loop indexes).
  Vec3 mean = {0, 0, 0};      // Σᵢ (ḧ + ζ − a)ᵢ; over n + 1, the Q part of (I − Q)
  Vec3 eta_zeta = {0, 0, 0};  // Σⱼ ηⱼ ζⱼ
  // The sums read the values just computed, not the arrays they were stored to (a vector load
  // of two fresh scalar stores stalls the core until both have landed).
  for (int j = 0; j < model.nodes; ++j) {
    const Vec3 free_accel = FreeAccelerationOf(q_dot + 3 * j);
    for (int k = 0; k < 3; ++k) {
      const int idx = 3 * j + k;
      const double zeta_k = -alpha * (q_dot[idx] - h_dot[idx]) - beta * (q[idx] - h[idx]);
      const double scratch_k = h_ddot[idx] + zeta_k - free_accel[k];
      zeta[idx] = zeta_k;
      scratch[idx] = scratch_k;
      mean[k] += scratch_k;
      eta_zeta[k] += eta[j] * zeta_k;
    }
  }

  // aᶜᵉ = (ḧ + ζ − a) − mean + (L̄ζ) − (1/(n+1)) Σⱼ ηⱼ ζⱼ  (30), the sums scaled where they
  // are used.
  double* accel_formation = ws.accel_formation.data();
  for (int i = 0; i < model.nodes; ++i) {
    const int at = 3 * i;
    Vec3 laplacian_zeta = {0, 0, 0};
    for (const GraphEntry& entry : model.graph.in_edges[i]) {
      const int from = 3 * entry.node;
      laplacian_zeta = {laplacian_zeta[0] + entry.weight * (zeta[at] - zeta[from]),
                        laplacian_zeta[1] + entry.weight * (zeta[at + 1] - zeta[from + 1]),
                        laplacian_zeta[2] + entry.weight * (zeta[at + 2] - zeta[from + 2])};
    }
    for (int k = 0; k < 3; ++k) {
      accel_formation[at + k] =
          scratch[at + k] - mean[k] * inv_nodes + laplacian_zeta[k] - eta_zeta[k] * inv_nodes;
    }
  }
}

namespace {

// One axis of the diffeomorphism of (45): ξ = tan(k (x − c)), k = π/(x_f − x_o).
struct RegionAxis {
  double scale;   // k
  double centre;  // c = (x_o + x_f)/2
};

RegionAxis AxisOf(double lo, double hi) { return {std::numbers::pi / (hi - lo), 0.5 * (lo + hi)}; }

// r*_axis = −Σᵢ gᵢ wᵢ / Σᵢ gᵢ² over all robots for one axis (offset 0 for x, 1 for y).
double CommonRegionCorrection(const Model& model, const Controls& controls, const RegionAxis& axis,
                              int offset, const double* q, const double* q_dot,
                              const Workspace& ws) {
  const double gamma1 = controls.gains.gamma1;
  const double gamma2 = controls.gains.gamma2;
  double numerator = 0.0;
  double denominator = 0.0;
  for (int i = 0; i < model.nodes; ++i) {
    const int idx = 3 * i + offset;
    const double position = q[idx];
    const double xi = std::tan(axis.scale * (position - axis.centre));
    const double sec2 = 1.0 + xi * xi;
    const double slope = axis.scale * sec2;  // gᵢ = ∂ξ/∂x
    const double velocity = q_dot[idx];
    const double xi_dot = slope * velocity;
    // p₁ = J̇q̇ + J(a + aᶜᵉ), with d/dt(k sec²u) = 2k² sec²u tan u ẋ.
    const double p1 = 2.0 * axis.scale * axis.scale * sec2 * xi * velocity * velocity +
                      slope * (FreeAccelerationOf(q_dot + 3 * i)[offset] + ws.accel_formation[idx]);
    const double w = p1 + gamma1 * xi_dot + gamma2 * xi;
    numerator += slope * w;
    denominator += slope * slope;
  }
  return -numerator / denominator;
}

}  // namespace

void CalcRegionCorrection(const Model& model, const Controls& controls, bool region_active,
                          const double* q, const double* q_dot, Workspace& ws) {
  if (!region_active || !controls.region) {
    ws.accel_region = {0.0, 0.0, 0.0};
    return;
  }
  const Box& outer = controls.region->outer;
  const double r_x =
      CommonRegionCorrection(model, controls, AxisOf(outer.x_lo, outer.x_hi), 0, q, q_dot, ws);
  const double r_y =
      CommonRegionCorrection(model, controls, AxisOf(outer.y_lo, outer.y_hi), 1, q, q_dot, ws);
  // aᶜⁱ = N₁ r* = r*: r* is already a common motion (50).
  ws.accel_region = {r_x, r_y, 0.0};
}

void CalcLeaderCorrection(const Model& model, const Controls& controls, bool region_active,
                          const double* q, const double* q_dot, Workspace& ws) {
  if (model.leader_mode != LeaderMode::kReference) {
    ws.accel_leader = {0.0, 0.0, 0.0};
    return;
  }
  const double alpha = controls.AlphaLeader();
  const double beta = controls.BetaLeader();
  const Vec3 free_accel = FreeAccelerationOf(q_dot);  // the leader's
  double residual[3];
  for (int k = 0; k < 3; ++k) {
    // b₃ = q̈₀ʳ − α_L(q̇₀ − q̇₀ʳ) − β_L(q₀ − q₀ʳ); the residual is b₃ − E₀q̈₁₂.
    const double b3 = ws.leader_ref_ddot[k] - alpha * (q_dot[k] - ws.leader_ref_dot[k]) -
                      beta * (q[k] - ws.leader_ref[k]);
    residual[k] = b3 - (free_accel[k] + ws.accel_formation[k] + ws.accel_region[k]);
  }
  if (region_active) {
    residual[0] = 0.0;  // the region owns the common x and y motions
    residual[1] = 0.0;
  }
  ws.accel_leader = {residual[0], residual[1], residual[2]};
}

bool RegionActive(const Model& model, const Controls& controls, const double* q) {
  if (!controls.region_enforced()) return false;
  const Box& inner = controls.region->inner;
  for (int i = 0; i < model.nodes; ++i) {
    if (!inner.Contains(q[3 * i], q[3 * i + 1])) return true;
  }
  return false;
}

void CalcAcceleration(const Model& model, const Controls& controls, bool region_active, double t,
                      const double* q, const double* q_dot, Workspace& ws, double* qddot,
                      const WheelMode* held_wheel_modes) {
  if (qddot == nullptr) qddot = ws.qddot.data();
  EvalReferences(model, t, ws);
  if (model.sensing) {
    CalcSensedCorrections(model, controls, region_active, q, q_dot, ws);
  } else {
    CalcFormationCorrection(model, controls, q, q_dot, ws);
    CalcRegionCorrection(model, controls, region_active, q, q_dot, ws);
    CalcLeaderCorrection(model, controls, region_active, q, q_dot, ws);
  }
  if (model.plant) {
    CalcPlantAcceleration(model, *model.plant, t, q, q_dot, held_wheel_modes, ws.plant,
                          ws.accel_formation.data(), ws.accel_region, ws.accel_leader, qddot);
    return;
  }
  // q̈ = a + aᶜ, aᶜ = aᶜᵉ + aᶜⁱ + aᴸ. The ideal loop keeps aᶜ in registers; the wheels' one
  // passes it through RealizableCorrection.
  const Vec3 region = ws.accel_region;
  const Vec3 leader = ws.accel_leader;
  const double* accel_formation = ws.accel_formation.data();
  if (model.actuation == Actuation::kWheels) {
    for (int i = 0; i < model.nodes; ++i) {
      const int at = 3 * i;
      const Vec3 free_accel = FreeAccelerationOf(q_dot + at);
      Vec3 correction;
      for (int k = 0; k < 3; ++k) correction[k] = accel_formation[at + k] + region[k] + leader[k];
      correction = RealizableCorrection(q[at + 2], correction);
      for (int k = 0; k < 3; ++k) qddot[at + k] = free_accel[k] + correction[k];
    }
    return;
  }
  for (int i = 0; i < model.nodes; ++i) {
    const int at = 3 * i;
    const Vec3 free_accel = FreeAccelerationOf(q_dot + at);
    for (int k = 0; k < 3; ++k) {
      qddot[at + k] = free_accel[k] + (accel_formation[at + k] + region[k] + leader[k]);
    }
  }
}

}  // namespace guk
