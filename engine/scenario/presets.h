#pragma once

// The presets of engine/presets/*.json, embedded in the binary at build time.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

namespace guk {

struct PresetFile {
  const char* name;
  const char* text;
};

const std::vector<PresetFile>& EmbeddedPresets();

struct PresetInfo {
  std::string name;
  std::string title;
  std::string kind;  // "scenario" | "sweep"
};

std::vector<PresetInfo> ListPresets();
std::optional<nlohmann::json> FindPreset(std::string_view name);

}  // namespace guk
