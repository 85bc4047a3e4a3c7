#include "engine/scenario/reader.h"

#include <charconv>
#include <cmath>

namespace guk::detail {

using nlohmann::json;

std::optional<double> ReadNumber(const json& value, const std::string& path, Bound bound,
                                 Errors& errors) {
  if (!value.is_number()) {
    errors.push_back({path, "must be a number, got " + Describe(value)});
    return std::nullopt;
  }
  const double number = value.get<double>();
  if (!std::isfinite(number)) {
    errors.push_back({path, "must be a finite number, got " + FormatNumber(number)});
    return std::nullopt;
  }
  if (bound == Bound::kPositive && !(number > 0)) {
    errors.push_back({path, "must be > 0, got " + FormatNumber(number)});
    return std::nullopt;
  }
  return number;
}

std::optional<long long> ReadInteger(const json& value, const std::string& path, Errors& errors) {
  if (value.is_number_integer()) return value.get<long long>();
  if (value.is_number_unsigned()) {
    errors.push_back({path, "must be an integer below 2^63, got " + value.dump()});
    return std::nullopt;
  }
  if (value.is_number_float()) {
    const double number = value.get<double>();
    if (number == std::trunc(number) && std::abs(number) < 9e15) {
      return static_cast<long long>(number);
    }
  }
  errors.push_back({path, "must be an integer, got " + Describe(value)});
  return std::nullopt;
}

std::optional<std::string> ReadString(const json& value, const std::string& path, Errors& errors) {
  if (value.is_string()) return value.get<std::string>();
  errors.push_back({path, "must be a string, got " + Describe(value)});
  return std::nullopt;
}

std::optional<std::string> ReadExpression(const json& value, const std::string& path,
                                          Errors& errors) {
  if (value.is_string()) return value.get<std::string>();
  if (value.is_number_integer() || value.is_number_unsigned()) return value.dump();
  if (value.is_number_float()) {
    if (auto number = ReadNumber(value, path, Bound::kAny, errors)) {
      char buffer[32];
      auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, *number);
      return std::string(buffer, end);
    }
    return std::nullopt;
  }
  errors.push_back({path, "must be an expression string or a number, got " + Describe(value)});
  return std::nullopt;
}

std::optional<bool> ReadBool(const json& value, const std::string& path, Errors& errors) {
  if (value.is_boolean()) return value.get<bool>();
  errors.push_back({path, "must be true or false, got " + Describe(value)});
  return std::nullopt;
}

bool ExpectObject(const json& value, const std::string& path, std::string_view what,
                  Errors& errors) {
  if (value.is_object()) return true;
  std::string message = "must be an object";
  if (!what.empty()) message.append(" ").append(what);
  message.append(", got ").append(Describe(value));
  errors.push_back({path, std::move(message)});
  return false;
}

const json* ObjectReader::Find(std::string_view key) const {
  if (!object_.is_object()) return nullptr;
  auto it = object_.find(key);
  return it == object_.end() ? nullptr : &*it;
}

void ObjectReader::RejectUnknownKeys(std::initializer_list<std::string_view> known) const {
  if (!object_.is_object()) return;
  for (const auto& [key, value] : object_.items()) {
    bool found = false;
    for (std::string_view k : known) found = found || k == key;
    if (found) continue;
    std::string valid;
    for (std::string_view k : known) valid += (valid.empty() ? "" : ", ") + std::string(k);
    errors_.push_back({PathOf(key), "unknown key, valid: " + valid});
  }
}

const json* ObjectReader::Require(std::string_view key) const {
  const json* value = Find(key);
  if (value == nullptr) errors_.push_back({PathOf(key), "is required"});
  return value;
}

std::optional<double> ObjectReader::Number(std::string_view key, Bound bound) const {
  const json* value = Find(key);
  return value ? ReadNumber(*value, PathOf(key), bound, errors_) : std::nullopt;
}

std::optional<double> ObjectReader::RequiredNumber(std::string_view key, Bound bound) const {
  const json* value = Require(key);
  return value ? ReadNumber(*value, PathOf(key), bound, errors_) : std::nullopt;
}

std::optional<long long> ObjectReader::Integer(std::string_view key) const {
  const json* value = Find(key);
  return value ? ReadInteger(*value, PathOf(key), errors_) : std::nullopt;
}

std::optional<std::string> ObjectReader::String(std::string_view key) const {
  const json* value = Find(key);
  return value ? ReadString(*value, PathOf(key), errors_) : std::nullopt;
}

std::optional<std::string> ObjectReader::Expression(std::string_view key) const {
  const json* value = Find(key);
  return value ? ReadExpression(*value, PathOf(key), errors_) : std::nullopt;
}

std::optional<bool> ObjectReader::Bool(std::string_view key) const {
  const json* value = Find(key);
  return value ? ReadBool(*value, PathOf(key), errors_) : std::nullopt;
}

}  // namespace guk::detail
