#include "server/http/request_reading.h"

#include <gtest/gtest.h>

#include <optional>
#include <string>

#include "server/http/request_route.h"

namespace guk::http {
namespace {

// Puts `bytes` into a fresh parser of `limits` until it is done or fails.
beast::error_code Parse(RequestLimits& limits, std::optional<RequestParser>& parser,
                        const std::string& bytes) {
  limits.Start(parser);
  parser->eager(true);
  beast::error_code ec;
  std::size_t used = 0;
  while (used < bytes.size() && !parser->is_done() && !ec) {
    const std::size_t n = parser->put(net::buffer(bytes.data() + used, bytes.size() - used), ec);
    if (n == 0 && !ec) break;
    used += n;
  }
  return ec;
}

std::string Chunked(const std::string& extension) {
  return "POST /api/scenarios HTTP/1.1\r\nHost: localhost\r\nTransfer-Encoding: chunked\r\n\r\n"
         "2" +
         extension + "\r\n{}\r\n0\r\n\r\n";
}

TEST(RequestReadingTest, AHeaderPastTheLimitIs431) {
  ServeOptions options;
  options.max_header = 256;
  RequestLimits limits(options);
  std::optional<RequestParser> parser;
  const auto ec =
      Parse(limits, parser,
            "GET / HTTP/1.1\r\nHost: localhost\r\nX: " + std::string(400, 'a') + "\r\n\r\n");
  ASSERT_EQ(ec, bhttp::error::header_limit);
  const auto refusal = ReadRefusal(ec, options, BufferLimit(options));
  ASSERT_TRUE(refusal);
  EXPECT_EQ(refusal->status, 431);
  EXPECT_EQ(refusal->code, "header_too_large");
  EXPECT_EQ(refusal->message, "the request header is larger than 256 bytes");
}

TEST(RequestReadingTest, ABodyPastTheLimitIs413) {
  ServeOptions options;
  options.max_body = 10;
  RequestLimits limits(options);
  std::optional<RequestParser> parser;
  const auto ec = Parse(limits, parser,
                        "POST /api/runs HTTP/1.1\r\nHost: localhost\r\nContent-Length: 11\r\n\r\n"
                        "{\"a\":12345}");
  ASSERT_EQ(ec, bhttp::error::body_limit);
  const auto refusal = ReadRefusal(ec, options, BufferLimit(options));
  ASSERT_TRUE(refusal);
  EXPECT_EQ(refusal->status, 413);
  EXPECT_EQ(refusal->message, "the request body is larger than 10 bytes");
}

TEST(RequestReadingTest, ChunkExtensionsPastTheBudgetAre400AndEachRequestStartsOver) {
  ServeOptions options;
  RequestLimits limits(options);
  std::optional<RequestParser> parser;
  const std::string within = ";x=" + std::string(kMaxChunkExtensionBytes - 10, 'a');
  // Within the budget, twice in a row: the count starts over with each request.
  EXPECT_FALSE(Parse(limits, parser, Chunked(within)));
  EXPECT_TRUE(parser->is_done());
  EXPECT_EQ(parser->get().body(), "{}");
  EXPECT_FALSE(Parse(limits, parser, Chunked(within)));
  EXPECT_TRUE(parser->is_done());

  const auto ec = Parse(limits, parser, Chunked(within + std::string(20, 'b')));
  ASSERT_EQ(ec, bhttp::error::bad_chunk_extension);
  const auto refusal = ReadRefusal(ec, options, BufferLimit(options));
  ASSERT_TRUE(refusal);
  EXPECT_EQ(refusal->status, 400);
  EXPECT_EQ(refusal->message,
            "malformed chunk extension, or more than 1024 bytes of them in one request");
}

TEST(RequestReadingTest, MalformedRequestsAre400AndAClosedConnectionIsNoAnswer) {
  ServeOptions options;
  RequestLimits limits(options);
  std::optional<RequestParser> parser;
  const auto ec = Parse(limits, parser, "GET / HTTP/1.1\r\nHost localhost\r\n\r\n");
  ASSERT_TRUE(ec);
  const auto refusal = ReadRefusal(ec, options, BufferLimit(options));
  ASSERT_TRUE(refusal);
  EXPECT_EQ(refusal->status, 400);
  EXPECT_EQ(refusal->message, "malformed HTTP request: " + ec.message());

  EXPECT_FALSE(ReadRefusal(bhttp::error::end_of_stream, options, BufferLimit(options)));
  EXPECT_FALSE(ReadRefusal(beast::error::timeout, options, BufferLimit(options)));
  EXPECT_FALSE(ReadRefusal(net::error::connection_reset, options, BufferLimit(options)));
  EXPECT_EQ(BufferLimit(options), options.max_header + (16 << 10));
}

TEST(RequestRouteTest, OnlyGetReadsFilesAndTheApiIsUnderApi) {
  EXPECT_TRUE(IsApiTarget("/api"));
  EXPECT_TRUE(IsApiTarget("/api/runs"));
  EXPECT_TRUE(IsApiTarget("/api?x=1"));
  EXPECT_FALSE(IsApiTarget("/apix"));
  EXPECT_FALSE(IsApiTarget("/index.html"));

  const api::Api api({});
  const StaticFiles files("/nonexistent-guk-web-root");
  const api::ApiResponse routed = Route(api, files, "POST", "/index.html", "{}");
  const api::Head& answer = api::HeadOf(routed);
  EXPECT_EQ(answer.status, 405);
  ASSERT_EQ(answer.headers.size(), 1u);
  EXPECT_EQ(answer.headers[0].first, "Allow");
  EXPECT_EQ(answer.headers[0].second, "GET, HEAD");
}

}  // namespace
}  // namespace guk::http
