// GET /api/openapi.json: the OpenAPI 3.1 document, embedded at build time from
// server/api/openapi/ (openapi.json with the scenario and sweep JSON Schemas), so the file in the
// repository is the one source and the server needs no file at run time.

#include <string_view>

#include "server/api/handlers.h"

namespace guk::api {

extern const std::string_view kOpenApiDocument;  // openapi_data.cc, generated

ApiResponse GetOpenApi(const Call&) {
  Ready answer;
  answer.body = std::string(kOpenApiDocument);
  return answer;
}

}  // namespace guk::api
