#pragma once

// Query parameters read with errors that name them: ?limit&offset, ?format, and numbers for
// samples.

#include <cstdint>
#include <optional>
#include <string>
#include <variant>

#include "server/api/api_types.h"

namespace guk::api {

struct Paging {
  std::int64_t limit = 50;
  std::int64_t offset = 0;
};
inline constexpr std::int64_t kMaxPageLimit = 1000;

std::variant<Paging, ApiResponse> ReadPaging(const Target& target);

// ?format=json (the default) or csv, for the tables a script downloads (samples, a sweep's
// summary).
enum class TableFormat { kJson, kCsv };
std::variant<TableFormat, ApiResponse> QueryFormat(const Target& target);

// The parameter as a finite double / an integer in [lo, hi]; absent: fallback. Errors are 400
// invalid_parameter with path "?NAME".
std::variant<double, ApiResponse> QueryNumber(const Target& target, const std::string& name,
                                              double fallback);
std::variant<std::int64_t, ApiResponse> QueryInteger(const Target& target, const std::string& name,
                                                     std::int64_t fallback, std::int64_t lo,
                                                     std::int64_t hi);

}  // namespace guk::api
