// libFuzzer: a point's folder in the Slurm spool, through the import's reader (LoadPointOutput,
// server/sweeps/point_import.h) as the watcher and `guk import` read it. The input is
// summary.json, a NUL byte, then samples.csv (without a NUL: all of it is summary.json and
// samples.csv is empty); both are written to a folder of their own and read as the output of
// the two-robot scenario below (t_end 0.5 at dt_out 0.1: 6 frames). A std::runtime_error naming
// the file is the answer to a bad point; any other exception, a crash, a leak or undefined
// behaviour is a finding, and so is an accepted point that is not the scenario's frames.

#include <stdlib.h>
#include <unistd.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <string_view>

#include "engine/frame_clock.h"
#include "engine/scenario/scenario_json.h"
#include "server/sweeps/point_import.h"

namespace {

namespace fs = std::filesystem;

const guk::Scenario& PointScenario() {
  static const guk::Scenario scenario = [] {
    const auto doc = nlohmann::json::parse(R"json({
      "version": 1, "name": "small",
      "robots": {"initial": [{"x": 0, "y": 0}, {"x": 1, "y": 1, "vx": 0.5}]},
      "topology": {"leader": [{"to": 1, "weight": 1}]},
      "leader": {"q": ["0.2*t", "0", "0"]},
      "formation": {"h": [["2*cos(t)", "2*sin(t)", "t"]]},
      "gains": {"alpha": 2, "beta": 1},
      "sim": {"t_end": 0.5, "dt_out": 0.1}})json");
    return *guk::ParseScenario(doc).scenario;
  }();
  return scenario;
}

const fs::path& PointFolder() {
  static const fs::path dir = [] {
    std::string name = (fs::temp_directory_path() / "fuzz_spool.XXXXXX").string();
    if (::mkdtemp(name.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
    return fs::path(name);
  }();
  return dir;
}

void Write(const fs::path& path, std::string_view text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(text.data(), static_cast<std::streamsize>(text.size()));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view input(reinterpret_cast<const char*>(data), size);
  const std::size_t split = input.find('\0');
  const fs::path& dir = PointFolder();
  Write(dir / "summary.json", input.substr(0, split));
  Write(dir / "samples.csv", split == std::string_view::npos ? "" : input.substr(split + 1));
  const guk::Scenario& scenario = PointScenario();
  try {
    const guk::sweeps::PointOutput out = guk::sweeps::LoadPointOutput(dir, scenario);
    // Accepted: the scenario's robots and frame instants, finite values, as many frames as the
    // summary says and at most the scenario's.
    const guk::FrameClock clock(scenario.sim);
    if (out.frames.empty() || static_cast<long>(out.frames.size()) > scenario.frame_count() ||
        out.summary["frames"] != out.frames.size()) {
      __builtin_trap();
    }
    for (const guk::storage::FrameRow& frame : out.frames) {
      if (frame.t != clock.FrameTime(frame.index) ||
          frame.values.size() != guk::kFrameFieldCount * 2) {
        __builtin_trap();
      }
      for (double v : frame.values) {
        if (!std::isfinite(v)) __builtin_trap();
      }
    }
  } catch (const std::runtime_error&) {
  }
  return 0;
}
