#pragma once

// Where `guk run X` and `guk validate X` get their document: a file, or a preset name.

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/scenario_config.h"

namespace guk::cli {

struct LoadedDocument {
  std::optional<nlohmann::json> doc;
  std::vector<ValidationError> errors;  // path "" names the file itself
};

// Reads X as a file if one exists, else as a preset name.
LoadedDocument LoadDocument(const std::string& file_or_preset);

// Prints "error: PATH: MESSAGE" lines to stderr ("error: MESSAGE" when the path is empty).
void PrintErrors(const std::vector<ValidationError>& errors, const std::string& source);

}  // namespace guk::cli
