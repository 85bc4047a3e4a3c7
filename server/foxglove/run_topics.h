#pragma once

// A run as Foxglove topics, the same for the live WebSocket (foxglove_session.h) and the MCAP
// file (run_export.h): JSON messages with the published Foxglove schemas, log time = simulated
// time, in the fixed frame "world" (x, y in metres, z = 0).
//
//   /run/ID/scene        foxglove.SceneUpdate: entity "robots" (an arrow per robot at (x, y)
//                        pointing along θ; the leader red, the followers blue) and entity
//                        "region" (line loops of the outer box of (44) and the inner box;
//                        orange while the region force acts, grey otherwise), every frame;
//                        with constraints that are regions in the plane, entity "constraints":
//                        a line list per bound (outer and inner) of each, the level sets of g at
//                        the frame's t (engine/constraint_level_sets.h) over the rectangle the
//                        run starts and leads in, widened by half its size on each side; orange
//                        while the constraint acts, grey otherwise.
//   /run/ID/transforms   foxglove.FrameTransforms: frame "run_ID/robot_i" in "world" per robot
//                        (i from 0, the leader).
//   /run/ID/metrics      guk.FormationMetrics: ‖eᵢ‖, ‖e‖, the torques Uᶜᵉ and Uᶜⁱ, the region
//                        flag and the closest pair's distance, for the Plot panel.
//   /run/ID/leader_path  foxglove.SceneUpdate: entity "leader_path", the leader's reference path
//                        q₀ʳ(t) over [0, t_end] as a line strip (no entity in network mode, where
//                        the leader follows no path); one message, at the run's first frame.

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/closest_pair.h"
#include "engine/constraint_level_sets.h"
#include "engine/frame.h"
#include "engine/scenario_config.h"

namespace guk::foxglove {

enum class TopicKind { kScene, kTransforms, kMetrics, kLeaderPath };
inline constexpr std::array<TopicKind, 4> kTopicKinds = {
    TopicKind::kScene, TopicKind::kTransforms, TopicKind::kMetrics, TopicKind::kLeaderPath};

struct TopicInfo {
  std::string name;              // "/run/ID/scene"
  std::string_view schema_name;  // "foxglove.SceneUpdate"
  std::string_view schema;       // its JSON schema text
};
// `run` names the run in topics and frames: its id on the server, the scenario's name for
// `guk run --mcap`.
TopicInfo Topic(std::string_view run, TopicKind kind);

// Simulated time in nanoseconds (MCAP's log time, the WebSocket's message timestamp).
std::uint64_t TimeNanoseconds(double t);

class RunTopics {
 public:
  // The leader path is sampled from the scenario's compiled references (engine/model.h).
  RunTopics(std::string run, const Scenario& scenario);

  // The region drawn from here on (a live `set` may move or remove it).
  void SetRegion(const std::optional<RegionConfig>& region) { region_ = region; }

  // The message of `kind` at `frame` (JSON text). kLeaderPath is the same at every frame.
  std::string Message(TopicKind kind, const Frame& frame);

  const std::string& run() const { return run_; }

  // Points of the leader path at most.
  static constexpr int kLeaderPathPoints = 1001;

 private:
  std::string Scene(const Frame& frame);
  void AppendConstraints(std::string& out, std::uint64_t ns, const Frame& frame);
  // The rectangle of the start positions, the leader path and the region's outer box, widened
  // by half its larger side on every side.
  void SetConstraintGrid(const Scenario& scenario);
  std::string Transforms(const Frame& frame) const;
  std::string Metrics(const Frame& frame);
  std::string LeaderPath(const Frame& frame) const;

  std::string run_;
  std::optional<RegionConfig> region_;
  std::vector<std::array<double, 2>> leader_path_;  // (x, y) of q₀ʳ, empty in network mode
  ClosestPairFinder closest_pair_;
  std::vector<double> q_;  // (x, y, θ) per robot, for the closest pair
  // Constraints given as data that are regions in the plane: the scenario, the rectangle their
  // level sets are traced on, whether those move with t, and the sets last traced.
  std::optional<Scenario> constrained_;
  PlaneGrid constraint_grid_;
  bool constraints_move_ = false;
  std::vector<ConstraintLevelSet> level_sets_;
};

// The region of the controls JSON a run publishes (runs::ControlsJson: {"region": null |
// {"enforce", "outer": {"x": [lo, hi], "y": [lo, hi]}, "inner": {…}}}).
std::optional<RegionConfig> RegionOfControls(const nlohmann::json& controls);

}  // namespace guk::foxglove
