#include "server/cli_input.h"

#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "engine/scenario/json_text.h"
#include "engine/scenario/presets.h"

namespace guk::cli {

LoadedDocument LoadDocument(const std::string& file_or_preset) {
  LoadedDocument out;
  std::error_code ec;
  if (std::filesystem::is_regular_file(file_or_preset, ec)) {
    std::ifstream in(file_or_preset, std::ios::binary);
    std::ostringstream text;
    text << in.rdbuf();
    if (!in && !in.eof()) {
      out.errors.push_back({"", "cannot read " + file_or_preset});
      return out;
    }
    auto parsed = ParseJsonText(text.str());
    if (auto* error = std::get_if<JsonTextError>(&parsed)) {
      out.errors.push_back(*error);
    } else {
      out.doc = std::move(std::get<nlohmann::json>(parsed));
    }
    return out;
  }
  if (auto preset = FindPreset(file_or_preset)) {
    out.doc = std::move(*preset);
    return out;
  }
  std::string names;
  for (const PresetInfo& preset : ListPresets()) names += (names.empty() ? "" : ", ") + preset.name;
  out.errors.push_back(
      {"", "'" + file_or_preset + "' is neither a file nor a preset (presets: " + names + ")"});
  return out;
}

void PrintErrors(const std::vector<ValidationError>& errors, const std::string& source) {
  for (const ValidationError& error : errors) {
    if (error.path.empty()) {
      std::cerr << "error: " << source << ": " << error.message << '\n';
    } else {
      std::cerr << "error: " << error.path << ": " << error.message << '\n';
    }
  }
}

}  // namespace guk::cli
