# The simulation library: no Beast, no SQLite, no threads of its own.
file(GLOB engine_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/expr/*.cc ${CMAKE_CURRENT_SOURCE_DIR}/scenario/*.cc)

# Presets ship inside the binary, so `guk run paper-fig3` works from any folder.
file(GLOB preset_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/presets/*.json)
set(preset_source ${CMAKE_CURRENT_BINARY_DIR}/preset_data.cc)
add_custom_command(
  OUTPUT ${preset_source}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${preset_source} -DPRESET_DIR=${CMAKE_CURRENT_SOURCE_DIR}/presets
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_presets.cmake
  DEPENDS ${preset_files} ${CMAKE_CURRENT_SOURCE_DIR}/embed_presets.cmake
  COMMENT "Embedding engine presets")

add_library(engine STATIC ${engine_sources} ${preset_source})
target_include_directories(engine PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(engine PUBLIC GUK_VERSION="${PROJECT_VERSION}")
target_link_libraries(engine PUBLIC Eigen3::Eigen Boost::headers nlohmann_json::nlohmann_json)
