// The WebSocket stream's target is read through the API's route table: the run of
// /api/runs/{id}/stream, and no run for any other path.

#include "server/http/request_route.h"

#include <gtest/gtest.h>

namespace guk::http {
namespace {

std::optional<std::int64_t> RunOf(const std::string& target) {
  return StreamRunId(api::ParseTarget(target));
}

TEST(StreamRunId, IsTheIdOfTheRouteTablesStreamPath) {
  EXPECT_EQ(RunOf("/api/runs/7/stream"), 7);
  EXPECT_EQ(RunOf("/api/runs/7/stream?fps=10&format=binary"), 7);
  EXPECT_EQ(RunOf("/api/runs/%37/stream"), 7);  // the path as decoded
}

TEST(StreamRunId, IsNoneForAnyOtherPathOrAnIdThatIsNotPositive) {
  for (const char* target :
       {"/api/runs/0/stream", "/api/runs/-3/stream", "/api/runs/x/stream", "/api/runs/7",
        "/api/runs/7/stream/more", "/api/runs/1/2/stream", "/api/sweeps/7/stream", "/stream",
        "/api/runs/%zz/stream", "/api/runs/99999999999999999999/stream"}) {
    EXPECT_FALSE(RunOf(target)) << target;
  }
}

}  // namespace
}  // namespace guk::http
