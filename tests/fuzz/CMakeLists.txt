# libFuzzer targets (issue 8 item 10), built only in a clang build with GUK_FUZZ=ON:
#   cmake -S . -B build-fuzz -DCMAKE_CXX_COMPILER=clang++ -DGUK_FUZZ=ON -DGUK_BUILD_TESTS=OFF
# Every library is then compiled with -fsanitize=fuzzer-no-link,address,undefined (top-level
# CMakeLists.txt), so a crash, an ASan/UBSan finding or a leak in any code a target reaches
# fails it. Each target gets a 30 s smoke run as a ctest test labelled `fuzz`, over its seed
# corpus in tests/fuzz/corpus/NAME plus what it found before (kept in the build folder).

set(GUK_FUZZ_SECONDS 30 CACHE STRING "Seconds of each fuzz smoke test")

function(guk_fuzz_target name)
  add_executable(${name} ${name}.cc)
  target_link_libraries(${name} PRIVATE ${ARGN})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  set(found ${CMAKE_BINARY_DIR}/fuzz-corpus/${name})
  file(MAKE_DIRECTORY ${found} ${CMAKE_BINARY_DIR}/fuzz-artifacts)
  add_test(NAME fuzz_smoke_${name}
           COMMAND ${name} -max_total_time=${GUK_FUZZ_SECONDS} -timeout=10 -rss_limit_mb=2048
                   -print_final_stats=1 -artifact_prefix=${CMAKE_BINARY_DIR}/fuzz-artifacts/
                   ${found} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  set_tests_properties(fuzz_smoke_${name} PROPERTIES LABELS fuzz
                       TIMEOUT 300 ENVIRONMENT "ASAN_OPTIONS=detect_leaks=1")
endfunction()

guk_fuzz_target(fuzz_expr engine_expr)
guk_fuzz_target(fuzz_scenario engine)
guk_fuzz_target(fuzz_sweep engine)
guk_fuzz_target(fuzz_http server_api)
guk_fuzz_target(fuzz_closest_pair engine)
guk_fuzz_target(fuzz_ws_command server_api)
guk_fuzz_target(fuzz_spool server_api)
