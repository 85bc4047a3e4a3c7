// The web root: MIME types, index.html, and every way out of the root refused.

#include "server/http/static_files.h"

#include <unistd.h>

#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

namespace guk::http {
namespace {

namespace fs = std::filesystem;

TEST(StaticFiles, MimeTypes) {
  EXPECT_EQ(MimeType("/a/index.html"), "text/html; charset=utf-8");
  EXPECT_EQ(MimeType("app.js"), "text/javascript; charset=utf-8");
  EXPECT_EQ(MimeType("m.mjs"), "text/javascript; charset=utf-8");
  EXPECT_EQ(MimeType("s.CSS"), "text/css; charset=utf-8");
  EXPECT_EQ(MimeType("d.json"), "application/json");
  EXPECT_EQ(MimeType("app.js.map"), "application/json");
  EXPECT_EQ(MimeType("i.svg"), "image/svg+xml");
  EXPECT_EQ(MimeType("i.png"), "image/png");
  EXPECT_EQ(MimeType("blob"), "application/octet-stream");
  EXPECT_EQ(MimeType("dir.d/blob"), "application/octet-stream");
}

// The text of the file an answer names (the connection streams it from disk).
std::string Served(const api::ApiResponse& answer) {
  const auto* streamed = std::get_if<api::Streamed>(&answer);
  if (!streamed || !std::holds_alternative<api::FileBody>(streamed->body)) return "";
  std::ifstream in(std::get<api::FileBody>(streamed->body).path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

class StaticFilesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("guk_static_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "web" / "sub");
    std::ofstream(dir_ / "web" / "index.html") << "root";
    std::ofstream(dir_ / "web" / "sub" / "index.html") << "sub";
    std::ofstream(dir_ / "web" / "a b.txt") << "spaced";
    std::ofstream(dir_ / "secret") << "secret";
    fs::create_symlink(dir_ / "secret", dir_ / "web" / "out");
    fs::create_symlink(dir_, dir_ / "web" / "up");
    fs::create_symlink(dir_ / "web" / "sub" / "index.html", dir_ / "web" / "in");
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(StaticFilesTest, ServesFilesAndIndexes) {
  const StaticFiles files(dir_ / "web");
  ASSERT_TRUE(files.available());
  EXPECT_EQ(Served(files.Get("/")), "root");
  EXPECT_EQ(Served(files.Get("/sub")), "sub");
  EXPECT_EQ(Served(files.Get("/sub/?x=1")), "sub");
  EXPECT_EQ(Served(files.Get("/a%20b.txt")), "spaced");
  EXPECT_EQ(Served(files.Get("/in")), "sub") << "a link that stays inside is fine";
  EXPECT_EQ(api::HeadOf(files.Get("/nope")).status, 404);
  EXPECT_FALSE(StaticFiles(dir_ / "missing").available());
  EXPECT_EQ(api::HeadOf(StaticFiles(dir_ / "missing").Get("/")).status, 404);
  EXPECT_TRUE(std::holds_alternative<api::Ready>(files.Get("/nope"))) << "an error names no file";
}

TEST_F(StaticFilesTest, RefusesEveryWayOut) {
  const StaticFiles files(dir_ / "web");
  for (const char* target :
       {"/../secret", "/%2e%2e/secret", "/%2E%2e%2fsecret", "/sub/../../secret",
        "/sub/%2e%2e/%2e%2e/secret", "/x%00", "/%5c..%5csecret", "/%2", "/%g0", "secret"}) {
    EXPECT_EQ(api::HeadOf(files.Get(target)).status, 400) << target;
  }
  EXPECT_EQ(api::HeadOf(files.Get("/%252e%252e/secret")).status, 404)
      << "decoded once: a name with %2e";
  EXPECT_EQ(api::HeadOf(files.Get("/out")).status, 403);
  EXPECT_EQ(api::HeadOf(files.Get("/up/secret")).status, 403);
}

}  // namespace
}  // namespace guk::http
