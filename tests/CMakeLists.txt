find_package(GTest REQUIRED)
include(GoogleTest)

# Unit tests of the engine, one file per engine module (tests/engine/{expr,scenario} mirror
# engine/{expr,scenario}).
file(GLOB engine_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/engine/*_test.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/engine/expr/*_test.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/engine/scenario/*_test.cc)
add_executable(engine_tests ${engine_test_sources})
target_link_libraries(engine_tests PRIVATE engine GTest::gtest_main)
target_compile_definitions(engine_tests PRIVATE GUK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(engine_tests DISCOVERY_TIMEOUT 60)
# The engine's dependency direction expr/ <- core <- scenario/ (engine/CMakeLists.txt).
add_test(NAME engine_layout COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/engine/check_layout.sh
                                    ${PROJECT_SOURCE_DIR})

# Unit tests of the server's parts; storage needs only SQLite, not the engine.
file(GLOB server_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/server/*_test.cc)
set(samples_csv_writer_test ${CMAKE_CURRENT_SOURCE_DIR}/server/samples_csv_writer_test.cc)
list(REMOVE_ITEM server_test_sources ${samples_csv_writer_test})
add_executable(server_tests ${server_test_sources})
target_link_libraries(server_tests PRIVATE storage GTest::gtest_main)
gtest_discover_tests(server_tests DISCOVERY_TIMEOUT 60)
# The CLI's samples.csv writer: a binary of its own, as it replaces the global operator new to
# count the allocations of the thread that adds frames.
add_executable(samples_csv_writer_tests ${samples_csv_writer_test})
target_link_libraries(samples_csv_writer_tests PRIVATE server GTest::gtest_main)
gtest_discover_tests(samples_csv_writer_tests DISCOVERY_TIMEOUT 60)

# Unit tests of the serve parts (tests/server/{api,http,runs} mirror server/{api,http,runs}).
file(GLOB serve_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/server/api/*_test.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/server/http/*_test.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/server/runs/*_test.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/server/sweeps/*_test.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/server/process/*_test.cc)
add_executable(serve_tests ${serve_test_sources})
target_link_libraries(serve_tests PRIVATE server GTest::gtest_main)
target_compile_definitions(serve_tests PRIVATE GUK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(serve_tests DISCOVERY_TIMEOUT 60)

# The CLI as a user meets it: the real `guk` binary run as a subprocess.
file(GLOB cli_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*_test.cc)
if(cli_test_sources)
  add_executable(cli_tests ${cli_test_sources})
  target_link_libraries(cli_tests PRIVATE engine GTest::gtest_main)
  target_compile_definitions(cli_tests PRIVATE GUK_BINARY="$<TARGET_FILE:guk>"
                                               GUK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(cli_tests guk)
  gtest_discover_tests(cli_tests DISCOVERY_TIMEOUT 60)
endif()

# The server as a client meets it: the real `guk serve` on an ephemeral port with a fresh
# database, spoken to over HTTP and WebSocket with Beast's client.
file(GLOB api_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/api/*.cc)
if(api_test_sources)
  add_executable(api_tests ${api_test_sources})
  target_include_directories(api_tests PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(api_tests PRIVATE Boost::headers nlohmann_json::nlohmann_json
                                          Threads::Threads GTest::gtest_main)
  target_compile_definitions(api_tests PRIVATE GUK_BINARY="$<TARGET_FILE:guk>"
                                               GUK_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                               GUK_VERSION="${PROJECT_VERSION}")
  add_dependencies(api_tests guk)
  gtest_discover_tests(api_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)
endif()

# The code reads one way: clang-format with the repository's .clang-format, checked, not fixed.
find_program(CLANG_FORMAT clang-format)
if(CLANG_FORMAT)
  file(GLOB_RECURSE formatted_sources CONFIGURE_DEPENDS
       ${PROJECT_SOURCE_DIR}/engine/*.cc ${PROJECT_SOURCE_DIR}/engine/*.h
       ${PROJECT_SOURCE_DIR}/server/*.cc ${PROJECT_SOURCE_DIR}/server/*.h
       ${PROJECT_SOURCE_DIR}/tests/*.cc ${PROJECT_SOURCE_DIR}/tests/*.h)
  add_test(NAME clang_format_clean
           COMMAND ${CLANG_FORMAT} --dry-run --Werror ${formatted_sources})
endif()

# Benchmarks (Google Benchmark): built with everything so they keep compiling, run by hand.
find_package(benchmark REQUIRED)
file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*_bench.cc)
add_executable(guk_bench ${bench_sources})
target_link_libraries(guk_bench PRIVATE engine guk_process benchmark::benchmark)

# guk run against an independent dense reference written in Python from DESIGN §2
# (tests/reference): every column of samples.csv on cases with complex eigenvalues, both leader
# modes, both actuations, the region on and off. Debian's python3, which has numpy and scipy.
find_program(GUK_REFERENCE_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(GUK_REFERENCE_PYTHON)
  add_test(NAME reference_agreement
           COMMAND ${GUK_REFERENCE_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/reference/compare.py
                   $<TARGET_FILE:guk>)
else()
  message(FATAL_ERROR "/usr/bin/python3 not found: run docker/install-deps.sh")
endif()

# Deployment: the OpenAPI contract against the real server, the scenario and sweep
# schemas against the presets and `guk validate`, the container files and the runtime libraries,
# and the Python package (clients/python) installed into a fresh venv, its test suite and the
# notebook docs/examples/study.ipynb against the real server; Debian's python3 with
# python3-jsonschema, numpy, pandas, python3-venv, nbconvert and ipykernel.
add_test(NAME openapi_contract
         COMMAND ${GUK_REFERENCE_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/openapi/openapi_check.py
                 $<TARGET_FILE:guk>)
add_test(NAME scenario_schema
         COMMAND ${GUK_REFERENCE_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/openapi/scenario_schema_check.py
                 ${PROJECT_SOURCE_DIR} $<TARGET_FILE:guk>)
add_test(NAME container_files
         COMMAND ${GUK_REFERENCE_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/docker/container_check.py
                 ${PROJECT_SOURCE_DIR} $<TARGET_FILE:guk>)
add_test(NAME python_client
         COMMAND ${GUK_REFERENCE_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/clients/python_package.py
                 ${PROJECT_SOURCE_DIR} $<TARGET_FILE:guk> suite)
add_test(NAME python_notebook
         COMMAND ${GUK_REFERENCE_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/clients/python_package.py
                 ${PROJECT_SOURCE_DIR} $<TARGET_FILE:guk> notebook)
set_tests_properties(python_notebook PROPERTIES TIMEOUT 600)
add_test(NAME doc_check
         COMMAND ${GUK_REFERENCE_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/docs/doc_check.py
                 ${PROJECT_SOURCE_DIR} $<TARGET_FILE:guk>)
set_tests_properties(python_client PROPERTIES ENVIRONMENT "GUK_BINARY=$<TARGET_FILE:guk>" TIMEOUT 300)
set_tests_properties(openapi_contract PROPERTIES TIMEOUT 300)
# The image built from docker/Dockerfile and run without a Docker engine (buildah, podman with
# runc, an mmdebstrap base; as root): tests/docker/image_test.sh. Alone (RUN_SERIAL): its build
# compiles the project inside the image on every core, which would push the tests beside it past
# their timeouts; `ctest -LE container` leaves it out.
add_test(NAME container_image
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/docker/image_test.sh ${PROJECT_SOURCE_DIR}
                 $<TARGET_FILE:guk>)
set_tests_properties(container_image PROPERTIES RUN_SERIAL TRUE TIMEOUT 3600 LABELS container)

# Browser tests of the dashboard (web/): node's test runner, playwright-core driving Debian's
# chromium against the real `guk serve` (docker/install-deps.sh installs node, chromium and
# web/node_modules). Screenshots land in the build folder.
find_program(NODE node)
if(NODE)
  add_test(NAME browser_tests
           COMMAND ${NODE} --test ${PROJECT_SOURCE_DIR}/tests/web/)
  set_tests_properties(browser_tests PROPERTIES
    ENVIRONMENT "GUK_BINARY=$<TARGET_FILE:guk>;GUK_SCREENSHOT_DIR=${CMAKE_BINARY_DIR}/screenshots"
    TIMEOUT 1200)
  # The Foxglove WebSocket and the MCAP files against @foxglove/ws-protocol, @mcap/core and the
  # schemas of @foxglove/schemas (web/node_modules, installed like the browser tests' packages).
  add_test(NAME foxglove_tests COMMAND ${NODE} --test ${PROJECT_SOURCE_DIR}/tests/foxglove/)
  set_tests_properties(foxglove_tests PROPERTIES ENVIRONMENT "GUK_BINARY=$<TARGET_FILE:guk>"
                                                 TIMEOUT 300)
else()
  message(FATAL_ERROR "node not found: run docker/install-deps.sh")
endif()

# Sweeps on a real one-node Slurm (Debian's slurm-wlm and munge): tests/slurm/cluster.sh starts
# munged, slurmctld and slurmd in a temp folder, runs the binary with SLURM_CONF set, stops them.
find_program(SLURMCTLD slurmctld PATHS /usr/sbin)
if(SLURMCTLD)
  add_executable(slurm_tests ${CMAKE_CURRENT_SOURCE_DIR}/slurm/slurm_test.cc
                             ${CMAKE_CURRENT_SOURCE_DIR}/api/api_client.cc)
  target_include_directories(slurm_tests PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(slurm_tests PRIVATE Boost::headers nlohmann_json::nlohmann_json
                                            Threads::Threads GTest::gtest_main)
  target_compile_definitions(slurm_tests PRIVATE GUK_BINARY="$<TARGET_FILE:guk>"
                                                 GUK_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                 GUK_VERSION="${PROJECT_VERSION}")
  add_dependencies(slurm_tests guk)
  add_test(NAME slurm_tests
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm/cluster.sh run
                   $<TARGET_FILE:slurm_tests>)
  set_tests_properties(slurm_tests PROPERTIES TIMEOUT 1200 RESOURCE_LOCK slurm)
else()
  message(FATAL_ERROR "slurmctld not found: run docker/install-deps.sh")
endif()
