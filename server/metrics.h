#pragma once

// Process-wide counters for GET /api/metrics (Prometheus text format). Any thread updates them
// through these small hooks (atomics; one mutex for the labelled request counts), so the run
// loop and the sessions only call a function and know nothing of the exposition format.

#include <cstdint>
#include <string>
#include <string_view>

namespace guk::metrics {

// One answered request: its route pattern ("/api/runs/{id}", "static", "unmatched"), method
// (a method HTTP does not define counts as "other"), status and the time it took to produce.
// The routes, the methods and the statuses the server answers are each a short fixed list, so
// the number of series is bounded whatever clients send.
void CountRequest(std::string_view route, std::string_view method, int status, double seconds);

void CountFramesSent(std::uint64_t frames);
void CountFramesDropped(std::uint64_t frames);  // skipped for a slow viewer (newest wins)
void ViewerOpened();
void ViewerClosed();

// The counters above in the exposition format, with # HELP and # TYPE lines.
std::string RenderCounters();

// "# HELP name help\n# TYPE name type\nname{labels} value\n" for one sample.
std::string Sample(std::string_view name, std::string_view type, std::string_view help,
                   double value, std::string_view labels = "");

}  // namespace guk::metrics
