# Log files (DESIGN §2 hal/log): MCAP writer and reader, Foxglove JSON schemas and
# message builders. Included from hal/CMakeLists.txt; paths relative to hal/.
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
target_sources(carenav_hal PRIVATE
  src/log/crc32.cpp
  src/log/mcap_writer.cpp
  src/log/mcap_reader.cpp
  src/log/foxglove_schemas.cpp
  src/log/foxglove_messages.cpp)
target_link_libraries(carenav_hal PRIVATE PkgConfig::ZSTD nlohmann_json::nlohmann_json)
add_executable(carenav-mcap-check src/log/mcap_check_main.cpp)
target_link_libraries(carenav-mcap-check PRIVATE carenav::hal carenav_warnings)
install(TARGETS carenav-mcap-check RUNTIME DESTINATION bin)
