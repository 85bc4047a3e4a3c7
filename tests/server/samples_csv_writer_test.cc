// samples.csv of `guk run`: the bytes are the header and AppendFrameRows of every frame, whatever
// the batches, and the thread that adds frames allocates nothing after the first one (the
// writer sizes and first touches the batches: README "Pages"). Allocations are counted per
// thread through a replaced global operator new, so this suite is a binary of its own.

#include "server/samples_csv_writer.h"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "engine/scenario/samples_csv.h"
#include "tests/support/counting_operator_new.h"

namespace guk::cli {
namespace {

std::filesystem::path TempFile() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  return std::filesystem::temp_directory_path() /
         ("guk_csv_" + std::to_string(::getpid()) + "_" + info->name() + ".csv");
}

Frame MakeFrame(long index, std::size_t robots) {
  Frame frame;
  frame.index = index;
  frame.t = 0.1 * static_cast<double>(index);
  frame.robots.resize(robots);
  for (std::size_t i = 0; i < robots; ++i) {
    RobotSample& r = frame.robots[i];
    r.x = static_cast<double>(index) + 1e-3 * static_cast<double>(i);
    r.y = -r.x / 7;
    r.theta = 1.0 / (1 + static_cast<double>(i));
    r.e_norm = 1e-9 * static_cast<double>(index);
  }
  frame.e_norm_total = static_cast<double>(robots) * 1e-9 * static_cast<double>(index);
  return frame;
}

std::string Read(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

TEST(SamplesCsvWriterTest, WritesTheHeaderAndEveryFramesRowsWhateverTheBatches) {
  // 1 robot: batches of 512 frames; 5: 204; 2 000: one frame a batch.
  for (const std::size_t robots : {std::size_t{1}, std::size_t{5}, std::size_t{2000}}) {
    for (const long frames : {0L, 1L, 2L, 205L, 1100L}) {
      if (robots == 2000 && frames > 205) continue;
      const std::filesystem::path path = TempFile();
      std::string expected = std::string(kSamplesCsvHeader) + '\n';
      {
        SamplesCsvWriter csv(path, robots);
        for (long k = 0; k < frames; ++k) {
          const Frame frame = MakeFrame(k, robots);
          AppendFrameRows(frame, expected);
          csv.Add(frame);
        }
        csv.Finish();
      }
      EXPECT_EQ(Read(path), expected) << robots << " robots, " << frames << " frames";
      std::filesystem::remove(path);
    }
  }
}

TEST(SamplesCsvWriterTest, TheAddingThreadAllocatesNothingAfterTheFirstFrame) {
  const std::filesystem::path path = TempFile();
  for (const std::size_t robots : {std::size_t{5}, std::size_t{300}}) {
    std::vector<Frame> frames;
    for (long k = 0; k < 3000; ++k) frames.push_back(MakeFrame(k, robots));
    SamplesCsvWriter csv(path, robots);
    csv.Add(frames[0]);
    const long before = testing::allocations_here;
    for (std::size_t k = 1; k < frames.size(); ++k) csv.Add(frames[k]);
    EXPECT_EQ(testing::allocations_here - before, 0) << robots << " robots";
    csv.Finish();
  }
  std::filesystem::remove(path);
}

TEST(SamplesCsvWriterTest, AFailedWriteIsFinishsErrorWithTheFile) {
  SamplesCsvWriter csv("/dev/full", 5);
  for (long k = 0; k < 500; ++k) csv.Add(MakeFrame(k, 5));
  try {
    csv.Finish();
    FAIL() << "no error for a full device";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/dev/full"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("No space left on device"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace guk::cli
