#pragma once

// What a run's shared state knows of a WebSocket viewer: somewhere to hand a message. The
// viewer serialises nothing itself and owns its own queue and strand.

#include <memory>
#include <string>

namespace guk::runs {

using Message = std::shared_ptr<const std::string>;

class Viewer {
 public:
  virtual ~Viewer() = default;
  // Any thread may call this; the viewer posts the message onto its own strand. `last` marks
  // the run's `end`: nothing follows it.
  virtual void Deliver(Message message, bool last) = 0;
};

}  // namespace guk::runs
