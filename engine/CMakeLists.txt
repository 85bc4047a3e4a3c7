# The simulation library: no Beast, no SQLite, no threads of its own.
# Three libraries, one per folder, so that the direction expr <- core <- scenario is enforced:
#   engine_expr      expr/: the expression language (no Eigen, no JSON);
#   engine_core      *.cc: the numerics (model, graph, constraint stack, integrator, simulation,
#                    metrics, diagnostics) on plain config structs;
#   engine_scenario  scenario/: everything that speaks the file formats (JSON reading,
#                    validation, generators, writers, presets, sweeps).
# The core compiles against a poisoned nlohmann/json.hpp (json_poison/) that stops the build
# with an #error, so no core file can include the JSON library, directly or through a
# scenario/ header (they all include it). The link order (scenario before core) also makes a
# call from the core into scenario/ an undefined symbol.
file(GLOB engine_expr_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/expr/*.cc)
file(GLOB engine_core_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
file(GLOB engine_scenario_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/scenario/*.cc)

# Presets ship inside the binary, so `guk run paper-fig3` works from any folder.
file(GLOB preset_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/presets/*.json)
set(preset_source ${CMAKE_CURRENT_BINARY_DIR}/preset_data.cc)
add_custom_command(
  OUTPUT ${preset_source}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${preset_source} -DPRESET_DIR=${CMAKE_CURRENT_SOURCE_DIR}/presets
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_presets.cmake
  DEPENDS ${preset_files} ${CMAKE_CURRENT_SOURCE_DIR}/embed_presets.cmake
  COMMENT "Embedding engine presets")

add_library(engine_expr STATIC ${engine_expr_sources})
target_include_directories(engine_expr PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(engine_expr BEFORE PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/json_poison)

add_library(engine_core STATIC ${engine_core_sources})
target_include_directories(engine_core BEFORE PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/json_poison)
target_compile_definitions(engine_core PUBLIC GUK_VERSION="${PROJECT_VERSION}")
target_link_libraries(engine_core PUBLIC engine_expr Eigen3::Eigen Boost::headers)

add_library(engine_scenario STATIC ${engine_scenario_sources} ${preset_source})
target_link_libraries(engine_scenario PUBLIC engine_core nlohmann_json::nlohmann_json)

# What the server, the CLI and the tests link: all three.
add_library(engine INTERFACE)
target_link_libraries(engine INTERFACE engine_scenario)
