#include "engine/metrics.h"

#include <algorithm>
#include <cmath>

#include "engine/region_geometry.h"
#include "engine/robot.h"

namespace guk {

void CalcFormationError(const Model& model, const double* q, const Workspace& ws, Frame& frame) {
  frame.e_norm_total = 0.0;
  for (int i = 0; i < model.nodes; ++i) {
    double e[3] = {0, 0, 0};
    for (const GraphEntry& entry : model.declared_graph().in_edges[i]) {
      const int j = entry.node;
      for (int k = 0; k < 3; ++k) {
        const double relative = q[3 * i + k] - q[3 * j + k];
        const double desired = ws.h[3 * i + k] - ws.h[3 * j + k];
        e[k] += entry.weight * (relative - desired);
      }
    }
    RobotSample& sample = frame.robots[i];
    sample.ex = e[0];
    sample.ey = e[1];
    sample.etheta = e[2];
    sample.e_norm = std::sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
    frame.e_norm_total += sample.e_norm;
  }
}

void CalcTorques(const Model& model, const double* q, const Workspace& ws, Frame& frame) {
  double unrealizable_sq = 0.0;
  for (int i = 0; i < model.nodes; ++i) {
    const Heading heading = Heading::Of(q[3 * i + 2]);
    const RobotParams& params = model.robot_params[i];
    Vec3 equality, inequality, total;
    for (int k = 0; k < 3; ++k) {
      const int idx = 3 * i + k;
      equality[k] = ws.accel_formation[idx] + ws.accel_leader[k];
      inequality[k] = ws.accel_region[k];
      total[k] = equality[k] + inequality[k];
    }
    const WheelTorques uce = TorquesFromForce(ControlForce(params, heading, equality));
    const WheelTorques uci = TorquesFromForce(ControlForce(params, heading, inequality));
    RobotSample& sample = frame.robots[i];
    sample.uce_r = uce.right;
    sample.uce_l = uce.left;
    sample.uci_r = uci.right;
    sample.uci_l = uci.left;
    const double lateral = UnrealizableForce(heading, total);
    unrealizable_sq += lateral * lateral;
  }
  frame.unrealizable_force = std::sqrt(unrealizable_sq);
}

SummaryAccumulator::SummaryAccumulator(const Model& model, const Controls& /*controls*/)
    : final_e_norm(model.nodes - 1, 0.0), max_e_norm(model.nodes - 1, 0.0) {
  if (model.actuation == Actuation::kWheels) max_unrealizable_force = 0.0;
  if (model.plant && model.plant->torque_limit && model.actuation == Actuation::kWheels) {
    saturation.emplace();
    saturation->limit = *model.plant->torque_limit;
  }
}

void SummaryAccumulator::Add(const Frame& frame, const Controls& controls) {
  const int followers = static_cast<int>(frame.robots.size()) - 1;
  for (int i = 1; i <= followers; ++i) {
    final_e_norm[i - 1] = frame.robots[i].e_norm;
    max_e_norm[i - 1] = std::max(max_e_norm[i - 1], frame.robots[i].e_norm);
  }
  final_e_norm_total = frame.e_norm_total;
  max_e_norm_total = std::max(max_e_norm_total, frame.e_norm_total);
  if (max_unrealizable_force) {
    max_unrealizable_force = std::max(*max_unrealizable_force, frame.unrealizable_force);
  }
  if (frame.region_active) ++region_active_frames;
  if (frame.closest_first >= 0 &&
      (!min_robot_distance || frame.min_robot_distance < min_robot_distance->distance)) {
    min_robot_distance =
        RobotDistance{frame.min_robot_distance, frame.t, frame.closest_first, frame.closest_second};
  }
  for (const RobotSample& r : frame.robots) {
    max_abs_uce = std::max({max_abs_uce, std::abs(r.uce_r), std::abs(r.uce_l)});
    max_abs_uci = std::max({max_abs_uci, std::abs(r.uci_r), std::abs(r.uci_l)});
  }
  settling.Add(frame.t, frame.e_norm_total);
  if (saturation) saturation->Add(frame);

  if (!controls.region) return;
  const Box& outer = controls.region->outer;
  for (int i = 0; i <= followers; ++i) {
    const RobotSample& r = frame.robots[i];
    const double distance = OuterBoxDistance(outer, r.x, r.y);
    if (!min_boundary_distance || distance < *min_boundary_distance) {
      min_boundary_distance = distance;
    }
  }
}

}  // namespace guk
