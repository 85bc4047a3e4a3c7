// libFuzzer: the sweep expander. The input is a sweep document ({"scenario": NAME or {…},
// "points": [...]}) whose scenario name resolves to the presets; every point is expanded and
// parsed. Errors are the answer; no input may crash, hang, leak or hit undefined behaviour.

#include <cstddef>
#include <cstdint>
#include <string_view>

#include "engine/scenario/json_text.h"
#include "engine/scenario/presets.h"
#include "engine/scenario/sweep.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  auto parsed = guk::ParseJsonText(text, 64);
  const auto* doc = std::get_if<nlohmann::json>(&parsed);
  if (doc == nullptr || !doc->is_object()) return 0;
  // Bounded, as the server bounds a sweep: the expander copies the scenario once per point.
  if (const auto points = doc->find("points"); points != doc->end() && points->size() > 64) {
    return 0;
  }
  (void)guk::ExpandSweep(*doc, [](const std::string& name) { return guk::FindPreset(name); });
  return 0;
}
