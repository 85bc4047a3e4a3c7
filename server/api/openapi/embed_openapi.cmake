# Writes a C++ source holding the OpenAPI document of GET /api/openapi.json: openapi.json with the
# scenario and sweep schemas (the files the dashboard's editor also reads) put in as
# components/schemas/Scenario and Sweep, their references rewritten to point there, and the version.
file(READ ${OPENAPI_DIR}/openapi.json document)
file(READ ${OPENAPI_DIR}/scenario.schema.json scenario)
file(READ ${OPENAPI_DIR}/sweep.schema.json sweep)
foreach(name scenario sweep)
  string(JSON ${name} REMOVE "${${name}}" "$schema")
  string(JSON ${name} REMOVE "${${name}}" "$id")
endforeach()
string(REPLACE "\"#/$defs/" "\"#/components/schemas/Scenario/$defs/" scenario "${scenario}")
string(REPLACE "https://guk-formation.local/schemas/scenario-v1.json" "#/components/schemas/Scenario"
       sweep "${sweep}")
string(JSON document SET "${document}" components schemas Scenario "${scenario}")
string(JSON document SET "${document}" components schemas Sweep "${sweep}")
string(JSON document SET "${document}" info version "\"${VERSION}\"")
set(body "// Generated from server/api/openapi/*.json; do not edit.\n#include <string_view>\n\nnamespace guk::api {\n\nextern const std::string_view kOpenApiDocument;\nconst std::string_view kOpenApiDocument = R\"guk_openapi(${document})guk_openapi\";\n\n}  // namespace guk::api\n")
file(WRITE ${OUTPUT}.tmp "${body}")
file(COPY_FILE ${OUTPUT}.tmp ${OUTPUT} ONLY_IF_DIFFERENT)
