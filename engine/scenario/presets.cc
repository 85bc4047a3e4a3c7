#include "engine/scenario/presets.h"

namespace guk {

std::vector<PresetInfo> ListPresets() {
  std::vector<PresetInfo> out;
  for (const PresetFile& file : EmbeddedPresets()) {
    const nlohmann::json doc = nlohmann::json::parse(file.text);
    const bool sweep = doc.value("kind", "scenario") == "sweep";
    out.push_back(
        {file.name, doc.value("title", std::string(file.name)), sweep ? "sweep" : "scenario"});
  }
  return out;
}

std::optional<nlohmann::json> FindPreset(std::string_view name) {
  for (const PresetFile& file : EmbeddedPresets()) {
    if (name == file.name) return nlohmann::json::parse(file.text);
  }
  return std::nullopt;
}

}  // namespace guk
