// The web root through the real server: a file is streamed from disk, so clients that never
// read a large file cost the server no memory of its size, and of web/node_modules only the
// files the page loads are served.

#include "tests/api/api_fixture.h"
#include "tests/api/slow_client.h"

namespace guk::apitest {
namespace {

TEST_F(ApiTest, ClientsThatNeverReadALargeFileDoNotHoldItInServerMemory) {
  constexpr std::size_t kFileBytes = std::size_t{60} << 20;
  {
    std::ofstream big(dir_ / "web" / "big.bin", std::ios::binary);
    const std::string block(1 << 20, 'x');
    for (std::size_t k = 0; k < kFileBytes / block.size(); ++k) big << block;
  }
  Start();
  const long before = server_->ResidentKiB();
  std::vector<std::unique_ptr<SlowClient>> clients;
  for (int k = 0; k < 12; ++k) {
    clients.push_back(std::make_unique<SlowClient>(port(), "/big.bin"));
    ASSERT_TRUE(clients.back()->connected());
  }
  // Each answer has begun: whatever the server holds for it, it holds now, until the write
  // deadline, since none of the clients reads on.
  for (auto& client : clients) EXPECT_EQ(client->StatusLine(), "HTTP/1.1 200 OK\r\n");
  const long after = server_->ResidentKiB();
  // Twelve files in memory would be 720 MiB; an open file and a socket buffer each are not.
  EXPECT_LT(after - before, 2 * static_cast<long>(kFileBytes >> 10))
      << "KiB, " << before << " KiB before";

  // The same file read to its end is whole; HEAD tells its size without a body.
  const HttpResult whole = Get(port(), "/big.bin");
  EXPECT_EQ(whole.status, 200);
  EXPECT_EQ(whole.body.size(), kFileBytes);
  EXPECT_EQ(whole.body.find_first_not_of('x'), std::string::npos);
  const HttpResult head = Http(port(), "HEAD", "/big.bin");
  EXPECT_EQ(head.status, 200);
  EXPECT_EQ(head.headers.at("content-length"), std::to_string(kFileBytes));
  EXPECT_EQ(head.body, "");
}

TEST_F(ApiTest, OfNodeModulesOnlyTheFilesThePageLoadsAreServed) {
  const fs::path modules = dir_ / "web" / "node_modules";
  fs::create_directories(modules / "uplot" / "dist");
  fs::create_directories(modules / "@codemirror" / "state" / "dist");
  fs::create_directories(modules / "playwright-core" / "lib");
  std::ofstream(modules / "uplot" / "dist" / "uPlot.esm.js") << "export default 1;\n";
  std::ofstream(modules / "uplot" / "dist" / "uPlot.min.css") << ".u-wrap {}\n";
  std::ofstream(modules / "uplot" / "package.json") << "{}\n";
  std::ofstream(modules / "@codemirror" / "state" / "dist" / "index.js") << "export {};\n";
  std::ofstream(modules / "@codemirror" / "state" / "dist" / "index.cjs") << "module = 1;\n";
  std::ofstream(modules / "playwright-core" / "lib" / "server.js") << "secret code\n";
  fs::create_symlink(modules, dir_ / "web" / "modules");
  Start();

  for (const std::string target :
       {"/node_modules/uplot/dist/uPlot.esm.js", "/node_modules/uplot/dist/uPlot.min.css",
        "/node_modules/@codemirror/state/dist/index.js",
        "/node_modules/%40codemirror/state/dist/index.js"}) {
    EXPECT_EQ(Get(port(), target).status, 200) << target;
  }
  EXPECT_EQ(Get(port(), "/node_modules/uplot/dist/uPlot.esm.js").body, "export default 1;\n");
  for (const std::string target :
       {"/node_modules/uplot/package.json", "/node_modules/@codemirror/state/dist/index.cjs",
        "/node_modules/playwright-core/lib/server.js", "/node_modules/", "/node_modules",
        "/./node_modules/playwright-core/lib/server.js", "//node_modules/uplot/package.json",
        "/modules/playwright-core/lib/server.js", "/modules/uplot/package.json"}) {
    const HttpResult r = Get(port(), target);
    EXPECT_EQ(r.status, 404) << target << ": " << r.body;
    EXPECT_EQ(r.json()["error"]["code"], "not_found") << target;
  }
  EXPECT_EQ(Http(port(), "HEAD", "/node_modules/playwright-core/lib/server.js").status, 404);
  EXPECT_EQ(Get(port(), "/app.js").status, 200) << "the page's own files are served as before";
}

}  // namespace
}  // namespace guk::apitest
