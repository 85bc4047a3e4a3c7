cmake_minimum_required(VERSION 3.25)
project(guk_formation VERSION 0.1.0 LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# ccache, where the machine has it, makes rebuilds of unchanged sources free.
find_program(GUK_CCACHE ccache)
if(GUK_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${GUK_CCACHE})
endif()

# Our code only: third-party headers come in as SYSTEM so -Werror judges us alone.
add_compile_options(-Wall -Wextra -Wpedantic -Werror)

# libFuzzer targets (tests/fuzz): a clang build in which every library is instrumented, at -O1
# with no debug info whatever the build type (these options come after the build type's flags,
# so they win): a cold build is then cheap enough for CI, and ASan still names every function.
option(GUK_FUZZ "Build the libFuzzer targets of tests/fuzz (needs clang)" OFF)
if(GUK_FUZZ)
  add_compile_options(-O1 -g0 -fsanitize=fuzzer-no-link,address,undefined,float-cast-overflow
                      -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined,float-cast-overflow)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(Threads REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(CLI11 2.1 REQUIRED)  # the `guk` command line (server/cli.cc)
find_package(PkgConfig REQUIRED)
# The stored sample blocks (server/storage/frame_blob.cc); Debian's libzstd-dev has no CMake
# package, only a pkg-config file.
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)

option(GUK_BUILD_TESTS "Build the GoogleTest suites" ON)

add_subdirectory(engine)
add_subdirectory(server)

if(GUK_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(GUK_FUZZ)
  enable_testing()
  add_subdirectory(tests/fuzz)
endif()
