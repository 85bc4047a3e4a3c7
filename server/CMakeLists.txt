# The `guk` executable: CLI entry (run, validate) with the engine linked in.
file(GLOB server_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
list(FILTER server_sources EXCLUDE REGEX ".*/main\\.cc$")

add_library(server STATIC ${server_sources})
target_include_directories(server PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(server PUBLIC engine Threads::Threads)

add_executable(guk main.cc)
target_link_libraries(guk PRIVATE server)
