# hal/laser: Hokuyo SCIP 2.0 codec, protocol session, TCP client, device model,
# recorded-scan files, and the carenav-laser-emulator executable.
find_package(ZLIB REQUIRED)
target_sources(carenav_hal PRIVATE
  src/laser/scip_codec.cpp
  src/laser/scip_session.cpp
  src/laser/scip_client.cpp
  src/laser/scip_device.cpp
  src/laser/recorded_scans.cpp)
target_link_libraries(carenav_hal PRIVATE ZLIB::ZLIB)

add_executable(carenav-laser-emulator app/carenav_laser_emulator.cpp)
target_link_libraries(carenav-laser-emulator PRIVATE carenav::hal carenav_warnings)
install(TARGETS carenav-laser-emulator RUNTIME DESTINATION bin)
