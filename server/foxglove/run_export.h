#pragma once

// A run as an MCAP file: the topics of run_topics.h, one message of each per frame (the leader
// path once, at the first frame), log time = publish time = simulated time. Written by
// `guk run … --mcap FILE` from the frames as the engine computes them, and by
// GET /api/runs/ID/export.mcap from the stored frames, with the region a stored `set` moved
// drawn in the frames after that event's time.

#include <cstdint>
#include <map>
#include <string>

#include "server/api/api_common.h"
#include "server/foxglove/mcap_writer.h"
#include "server/foxglove/run_topics.h"

namespace guk::foxglove {

class McapRunRecorder {
 public:
  McapRunRecorder(std::string run, const Scenario& scenario);
  void SetRegion(const std::optional<RegionConfig>& region) { topics_.SetRegion(region); }
  void Add(const Frame& frame);
  void Finish() { writer_.Finish(); }
  // The file's bytes written since the last call.
  std::string TakeOutput() { return writer_.TakeOutput(); }

 private:
  RunTopics topics_;
  McapWriter writer_;
  std::map<TopicKind, std::uint16_t> channels_;
  bool first_ = true;
};

// GET /api/runs/ID/export.mcap: the stored frames (a running run's so far) as an MCAP file,
// streamed in pieces of about a megabyte.
api::ApiResponse ExportMcap(const api::Call& call);

}  // namespace guk::foxglove
