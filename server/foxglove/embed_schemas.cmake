# Writes a C++ source holding the JSON schemas of the Foxglove topics (server/foxglove/schemas/):
# foxglove.SceneUpdate and foxglove.FrameTransforms as @foxglove/schemas publishes them, and
# guk.FormationMetrics, the metrics topic's own.
file(READ ${SCHEMA_DIR}/foxglove.SceneUpdate.json scene_update)
file(READ ${SCHEMA_DIR}/foxglove.FrameTransforms.json frame_transforms)
file(READ ${SCHEMA_DIR}/guk.FormationMetrics.json formation_metrics)
set(body "// Generated from server/foxglove/schemas/*.json; do not edit.\n#include <string_view>\n\nnamespace guk::foxglove {\n\n")
foreach(pair "kSceneUpdateSchema;scene_update" "kFrameTransformsSchema;frame_transforms"
             "kFormationMetricsSchema;formation_metrics")
  list(GET pair 0 symbol)
  list(GET pair 1 variable)
  string(APPEND body "extern const std::string_view ${symbol};\nconst std::string_view ${symbol} = R\"guk_schema(${${variable}})guk_schema\";\n\n")
endforeach()
string(APPEND body "}  // namespace guk::foxglove\n")
file(WRITE ${OUTPUT}.tmp "${body}")
file(COPY_FILE ${OUTPUT}.tmp ${OUTPUT} ONLY_IF_DIFFERENT)
