# hal/laser: SCIP 2.0 codec, stream framing, protocol session, recorded scans,
# the client against the emulator process, and the no-allocation proof.
find_package(ZLIB REQUIRED)
carenav_test(test_hal_laser
  SOURCES
    test_scip_codec.cpp
    test_scip_session.cpp
    test_recorded_scans.cpp
  LIBS carenav::hal ZLIB::ZLIB
  LABELS hal)

# The client against carenav-laser-emulator started as a separate process.
carenav_test(test_hal_laser_emulator
  SOURCES test_scip_emulator.cpp
  LIBS carenav::hal
  LABELS hal)
target_include_directories(test_hal_laser_emulator PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_compile_definitions(test_hal_laser_emulator PRIVATE
  CARENAV_LASER_EMULATOR="$<TARGET_FILE:carenav-laser-emulator>")
add_dependencies(test_hal_laser_emulator carenav-laser-emulator)

# Own executable: it links the counting operator new (tests/support).
carenav_test(test_hal_laser_allocation
  SOURCES test_scip_allocation.cpp
  LIBS carenav::hal carenav_test_alloc_hook
  LABELS hal)
