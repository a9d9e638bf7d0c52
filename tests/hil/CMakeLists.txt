# Hardware-in-loop (DESIGN §3, issue 3): carenav-canbus, carenav-drive-emulator and
# carenav as three processes on the userspace virtual CAN bus. Real time, so each
# case takes seconds; ctest -L hil.
carenav_test(test_hil SOURCES test_hil.cpp LIBS carenav::hal nlohmann_json::nlohmann_json LABELS hil SERIAL)
target_include_directories(test_hil PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_compile_definitions(test_hil PRIVATE
  CARENAV_BIN="$<TARGET_FILE:carenav>"
  CANBUS_BIN="$<TARGET_FILE:carenav-canbus>"
  DRIVE_EMULATOR_BIN="$<TARGET_FILE:carenav-drive-emulator>"
  LASER_EMULATOR_BIN="$<TARGET_FILE:carenav-laser-emulator>")
add_dependencies(test_hil carenav carenav-canbus carenav-drive-emulator carenav-laser-emulator)
