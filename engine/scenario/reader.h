#pragma once

// Typed reading of a JSON document with every violation recorded under its JSON pointer
// (RFC 6901). The scenario parser and its generators read through these helpers so that all
// errors of a document are collected in one pass and worded the same way.

#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/scenario/error_format.h"
#include "engine/scenario_config.h"

namespace guk::detail {

using Errors = std::vector<ValidationError>;

// The message helpers are public (engine/scenario/error_format.h); the readers use them
// unqualified.
using guk::Describe;
using guk::FormatNumber;
using guk::Pointer;
using guk::Quote;

// What a number must satisfy besides being finite.
enum class Bound { kAny, kPositive };

// Readers of a single value at `path`. Each returns nullopt and records an error when the
// value has the wrong type or range.
std::optional<double> ReadNumber(const nlohmann::json& value, const std::string& path, Bound bound,
                                 Errors& errors);
std::optional<long long> ReadInteger(const nlohmann::json& value, const std::string& path,
                                     Errors& errors);
std::optional<std::string> ReadString(const nlohmann::json& value, const std::string& path,
                                      Errors& errors);
// An expression: a string, or a number turned into its shortest round-trip text.
std::optional<std::string> ReadExpression(const nlohmann::json& value, const std::string& path,
                                          Errors& errors);
std::optional<bool> ReadBool(const nlohmann::json& value, const std::string& path, Errors& errors);
// A JSON object; otherwise an error "must be an object <what>, got …".
bool ExpectObject(const nlohmann::json& value, const std::string& path, std::string_view what,
                  Errors& errors);

// The fields of one JSON object at `path`. A missing optional field yields nullopt without an
// error (the caller applies the default); a missing required field records "is required".
class ObjectReader {
 public:
  ObjectReader(const nlohmann::json& object, std::string path, Errors& errors)
      : object_(object), path_(std::move(path)), errors_(errors) {}

  const std::string& path() const { return path_; }
  std::string PathOf(std::string_view key) const { return Pointer(path_, key); }
  Errors& errors() const { return errors_; }
  const nlohmann::json* Find(std::string_view key) const;
  // Find, recording "is required" when the key is missing.
  const nlohmann::json* Require(std::string_view key) const;

  std::optional<double> Number(std::string_view key, Bound bound = Bound::kAny) const;
  std::optional<double> RequiredNumber(std::string_view key, Bound bound = Bound::kAny) const;
  std::optional<long long> Integer(std::string_view key) const;
  std::optional<std::string> String(std::string_view key) const;
  std::optional<std::string> Expression(std::string_view key) const;
  std::optional<bool> Bool(std::string_view key) const;

  // Records "unknown key, valid: …" under the pointer of every key not in `known`, so that a
  // misspelt field ("gama1") is an error instead of a silent default.
  void RejectUnknownKeys(std::initializer_list<std::string_view> known) const;

 private:
  const nlohmann::json& object_;
  std::string path_;
  Errors& errors_;
};

}  // namespace guk::detail
