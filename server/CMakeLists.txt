# SQLite storage (server/storage/): independent of the engine, so it builds and tests alone.
file(GLOB storage_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/storage/*.cc)
add_library(storage STATIC ${storage_sources})
target_include_directories(storage PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(storage PUBLIC SQLite::SQLite3 Threads::Threads)

# The `guk` executable: CLI entry (run, validate) with the engine linked in.
file(GLOB server_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
list(FILTER server_sources EXCLUDE REGEX ".*/main\\.cc$")

add_library(server STATIC ${server_sources})
target_include_directories(server PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(server PUBLIC engine storage Threads::Threads)

add_executable(guk main.cc)
target_link_libraries(guk PRIVATE server)
