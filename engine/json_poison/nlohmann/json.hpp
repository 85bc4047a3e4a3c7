// Found first on the include path of engine/ and engine/expr/ (engine/CMakeLists.txt): the core
// is kept apart from I/O, and JSON belongs to engine/scenario/. A core file that includes a
// scenario/ header or the JSON library itself stops here.
#error "engine core includes nlohmann/json.hpp: JSON belongs to engine/scenario/ (see engine/CMakeLists.txt)"
