#pragma once

// What a run knows of a WebSocket viewer: the format it takes frames in and two ways to hand
// it a message. The viewer serialises nothing itself and owns its own queue and strand.

#include <memory>
#include <string>

#include "server/runs/frame_codec.h"

namespace guk::runs {

using Message = std::shared_ptr<const std::string>;

class Viewer {
 public:
  virtual ~Viewer() = default;
  virtual StreamFormat format() const = 0;
  // Any thread may call these; the viewer posts the message onto its own strand.
  // A frame: the newest wins, one not yet sent is replaced.
  virtual void DeliverFrame(Message frame) = 0;
  // A message that must arrive (status, error, end). `last` marks the run's `end`: the newest
  // frame not yet sent goes first, nothing follows it.
  virtual void Deliver(Message message, bool last) = 0;
};

}  // namespace guk::runs
