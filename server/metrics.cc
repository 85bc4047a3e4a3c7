#include "server/metrics.h"

#include <array>
#include <atomic>
#include <map>
#include <mutex>
#include <sstream>
#include <tuple>

namespace guk::metrics {

namespace {

// Upper bounds of the request duration histogram, in seconds (Prometheus' defaults, from 1 ms).
constexpr std::array<double, 12> kBuckets = {0.001, 0.005, 0.01, 0.025, 0.05, 0.1,
                                             0.25,  0.5,   1,    2.5,   5,    10};

struct Registry {
  std::atomic<std::uint64_t> frames_sent{0};
  std::atomic<std::uint64_t> frames_dropped{0};
  std::atomic<std::int64_t> viewers{0};
  std::mutex mutex;  // guards what follows
  std::map<std::tuple<std::string, std::string, int>, std::uint64_t> requests;
  std::array<std::uint64_t, kBuckets.size()> buckets{};  // not cumulative; summed when shown
  std::uint64_t count = 0;
  double sum = 0;
};

Registry& Get() {
  static Registry registry;
  return registry;
}

std::string Number(double value) {
  std::ostringstream out;
  out.precision(17);
  out << value;
  return out.str();
}

// A label value with \, " and newlines escaped, as the exposition format asks.
std::string Escape(std::string_view text) {
  std::string out;
  for (const char c : text) {
    if (c == '\\' || c == '"') out += '\\';
    out += c == '\n' ? 'n' : c;
  }
  return out;
}

// The request methods of HTTP (RFC 9110 §9 and PATCH, RFC 5789); any other name a client
// sends is counted as "other", so that made-up methods cannot grow the series without bound.
std::string_view MethodLabel(std::string_view method) {
  static constexpr std::array<std::string_view, 9> kMethods = {
      "GET", "HEAD", "POST", "PUT", "DELETE", "CONNECT", "OPTIONS", "TRACE", "PATCH"};
  for (const std::string_view known : kMethods) {
    if (method == known) return known;
  }
  return "other";
}

}  // namespace

void CountRequest(std::string_view route, std::string_view method, int status, double seconds) {
  Registry& r = Get();
  std::lock_guard lock(r.mutex);
  ++r.requests[{std::string(route), std::string(MethodLabel(method)), status}];
  for (std::size_t k = 0; k < kBuckets.size(); ++k) {
    if (seconds <= kBuckets[k]) {
      ++r.buckets[k];
      break;
    }
  }
  ++r.count;
  r.sum += seconds;
}

void CountFramesSent(std::uint64_t frames) { Get().frames_sent += frames; }
void CountFramesDropped(std::uint64_t frames) { Get().frames_dropped += frames; }
void ViewerOpened() { ++Get().viewers; }
void ViewerClosed() { --Get().viewers; }

std::string Sample(std::string_view name, std::string_view type, std::string_view help,
                   double value, std::string_view labels) {
  std::ostringstream out;
  out << "# HELP " << name << ' ' << help << "\n# TYPE " << name << ' ' << type << '\n' << name;
  if (!labels.empty()) out << '{' << labels << '}';
  out << ' ' << Number(value) << '\n';
  return out.str();
}

std::string RenderCounters() {
  Registry& r = Get();
  std::ostringstream out;
  out << Sample("guk_viewers", "gauge", "WebSocket viewers connected now.",
                static_cast<double>(r.viewers.load()))
      << Sample("guk_frames_sent_total", "counter", "Frames sent to WebSocket viewers.",
                static_cast<double>(r.frames_sent.load()))
      << Sample("guk_frames_dropped_total", "counter",
                "Frames a slow viewer skipped because a newer one was ready (newest wins).",
                static_cast<double>(r.frames_dropped.load()));
  std::lock_guard lock(r.mutex);
  out << "# HELP guk_http_requests_total Requests answered, by route pattern, method and status.\n"
         "# TYPE guk_http_requests_total counter\n";
  for (const auto& [key, count] : r.requests) {
    const auto& [route, method, status] = key;
    out << "guk_http_requests_total{route=\"" << Escape(route) << "\",method=\"" << Escape(method)
        << "\",status=\"" << status << "\"} " << count << '\n';
  }
  out << "# HELP guk_http_request_duration_seconds Time to produce an answer.\n"
         "# TYPE guk_http_request_duration_seconds histogram\n";
  std::uint64_t cumulative = 0;
  for (std::size_t k = 0; k < kBuckets.size(); ++k) {
    cumulative += r.buckets[k];
    out << "guk_http_request_duration_seconds_bucket{le=\"" << Number(kBuckets[k]) << "\"} "
        << cumulative << '\n';
  }
  out << "guk_http_request_duration_seconds_bucket{le=\"+Inf\"} " << r.count << '\n'
      << "guk_http_request_duration_seconds_sum " << Number(r.sum) << '\n'
      << "guk_http_request_duration_seconds_count " << r.count << '\n';
  return out.str();
}

}  // namespace guk::metrics
