#include "engine/scenario/error_format.h"

namespace guk {

using nlohmann::json;

std::string Quote(std::string_view text) {
  constexpr std::size_t kMax = 40;
  std::string shown(text);
  if (shown.size() > kMax) {
    std::size_t cut = kMax - 3;
    while (cut > 0 && (static_cast<unsigned char>(shown[cut]) & 0xC0) == 0x80) --cut;
    shown = shown.substr(0, cut) + "...";
  }
  return json(shown).dump(-1, ' ', false, json::error_handler_t::replace);
}

std::string Describe(const json& value) {
  switch (value.type()) {
    case json::value_t::string:
      return "string " + Quote(value.get_ref<const std::string&>());
    case json::value_t::number_integer:
    case json::value_t::number_unsigned:
    case json::value_t::number_float:
      return "number " + value.dump();
    case json::value_t::boolean:
      return value.get<bool>() ? "true" : "false";
    case json::value_t::null:
      return "null";
    case json::value_t::array:
      return "an array";
    case json::value_t::object:
      return "an object";
    default:
      return "binary data";
  }
}

}  // namespace guk
