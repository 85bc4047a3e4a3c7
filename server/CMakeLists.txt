# SQLite storage (server/storage/): independent of the engine, so it builds and tests alone.
file(GLOB storage_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/storage/*.cc)
add_library(storage STATIC ${storage_sources})
target_include_directories(storage PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(storage PUBLIC SQLite::SQLite3 Boost::headers Threads::Threads
                      PRIVATE PkgConfig::ZSTD)

# Process configuration (process/): what the programs (`guk`, the benchmarks) set for the whole
# process, such as the allocator's policy for the heap runs free. Not the engine's business.
add_library(guk_process STATIC ${CMAKE_CURRENT_SOURCE_DIR}/process/heap_policy.cc)
target_include_directories(guk_process PUBLIC ${PROJECT_SOURCE_DIR})

# What a request reaches once its bytes are read (server_api): the REST API, runs, sweeps, the
# request checks, routing and the web root. The fuzz target of HTTP requests (tests/fuzz) links
# this alone, without the CLI or the socket sessions.
file(GLOB server_api_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/api/*.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/runs/*.cc ${CMAKE_CURRENT_SOURCE_DIR}/sweeps/*.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/metrics.cc ${CMAKE_CURRENT_SOURCE_DIR}/request_log.cc)
list(APPEND server_api_sources
     ${CMAKE_CURRENT_SOURCE_DIR}/http/access.cc ${CMAKE_CURRENT_SOURCE_DIR}/http/request_checks.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/http/request_reading.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/http/request_route.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/http/static_files.cc)
# Foxglove (foxglove/): the run as Foxglove topics and as an MCAP file (GET export.mcap) with
# the API; the WebSocket session on /foxglove with the other sessions, in `server`.
list(APPEND server_api_sources ${CMAKE_CURRENT_SOURCE_DIR}/foxglove/mcap_writer.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/foxglove/run_topics.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/foxglove/run_export.cc)

# The `guk` executable: CLI entry (run, validate, serve) with the engine linked in; the server
# is Boost.Beast over Asio (header-only in Boost 1.74).
file(GLOB server_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/http/*.cc ${CMAKE_CURRENT_SOURCE_DIR}/foxglove/*.cc)
list(FILTER server_sources EXCLUDE REGEX ".*/main\\.cc$")
list(REMOVE_ITEM server_sources ${server_api_sources})

# The OpenAPI document of GET /api/openapi.json, embedded from server/api/openapi/ (one source).
file(GLOB openapi_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/api/openapi/*)
set(openapi_source ${CMAKE_CURRENT_BINARY_DIR}/openapi_data.cc)
add_custom_command(
  OUTPUT ${openapi_source}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${openapi_source} -DVERSION=${PROJECT_VERSION}
          -DOPENAPI_DIR=${CMAKE_CURRENT_SOURCE_DIR}/api/openapi
          -P ${CMAKE_CURRENT_SOURCE_DIR}/api/openapi/embed_openapi.cmake
  DEPENDS ${openapi_files}
  COMMENT "Embedding the OpenAPI document")
# One raw string of ~80 KB: clang's -Wpedantic warns past the 65 536 characters the standard
# asks compilers to support (GCC and clang both take it).
set_source_files_properties(${openapi_source} PROPERTIES COMPILE_OPTIONS -Wno-overlength-strings)

# The JSON schemas of the Foxglove topics, embedded from server/foxglove/schemas/.
file(GLOB foxglove_schema_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/foxglove/schemas/*)
set(foxglove_schemas_source ${CMAKE_CURRENT_BINARY_DIR}/foxglove_schemas.cc)
add_custom_command(
  OUTPUT ${foxglove_schemas_source}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${foxglove_schemas_source}
          -DSCHEMA_DIR=${CMAKE_CURRENT_SOURCE_DIR}/foxglove/schemas
          -P ${CMAKE_CURRENT_SOURCE_DIR}/foxglove/embed_schemas.cmake
  DEPENDS ${foxglove_schema_files} ${CMAKE_CURRENT_SOURCE_DIR}/foxglove/embed_schemas.cmake
  COMMENT "Embedding the Foxglove schemas")

# NLopt (Debian's libnlopt-cxx-dev) searches the optimisation studies (sweeps/optimizer.cc).
find_package(PkgConfig REQUIRED)
pkg_check_modules(NLOPT REQUIRED IMPORTED_TARGET nlopt_cxx)

add_library(server_api STATIC ${server_api_sources} ${openapi_source} ${foxglove_schemas_source})
target_include_directories(server_api PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(server_api PUBLIC engine storage guk_process Boost::headers Threads::Threads
                                        PkgConfig::NLOPT)

add_library(server STATIC ${server_sources})
target_link_libraries(server PUBLIC server_api PRIVATE CLI11::CLI11)

add_executable(guk main.cc)
target_link_libraries(guk PRIVATE server)
# A `guk run` is a whole process: a quarter of its start was the kernel mapping and
# relocating libstdc++ and libgcc, so guk carries them itself (`guk --version` 5.4 -> 4.1 ms).
# Sanitizer and fuzz builds keep the shared runtime that their interceptors expect.
option(GUK_STATIC_CXX_RUNTIME "Link libstdc++ and libgcc into guk" ON)
if(GUK_STATIC_CXX_RUNTIME AND NOT GUK_FUZZ AND NOT CMAKE_CXX_FLAGS MATCHES "-fsanitize")
  target_link_options(guk PRIVATE -static-libstdc++ -static-libgcc)
endif()
