// What the CLI tests share: the real `guk` binary run in a fresh folder per test, with its exit
// code, stdout and stderr captured as a script would see them.

#pragma once

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

namespace guk::testing {

struct CliResult {
  int exit_code;
  std::string out;
  std::string err;
};

inline std::string ReadFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// A folder of its own per test (named after the test, emptied before and removed after), in
// which `Guk(args)` runs the binary.
class CliFixture : public ::testing::Test {
 protected:
  explicit CliFixture(std::string prefix) : prefix_(std::move(prefix)) {}

  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           (prefix_ + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  // Runs `guk ARGS` in the test's folder.
  CliResult Guk(const std::string& args) {
    const std::string command =
        "cd '" + dir_.string() + "' && '" GUK_BINARY "' " + args + " >stdout.txt 2>stderr.txt";
    const int status = std::system(command.c_str());
    return {WEXITSTATUS(status), ReadFile(dir_ / "stdout.txt"), ReadFile(dir_ / "stderr.txt")};
  }

  void Write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name) << text;
  }

  std::filesystem::path dir_;

 private:
  std::string prefix_;
};

}  // namespace guk::testing
