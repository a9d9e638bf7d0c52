# --- can-bus: CAN transport layer (SocketCAN, virtual bus, tools) ---
carenav_test(test_can_transport
  SOURCES test_can_frame_util.cpp test_virtual_bus_wire.cpp test_virtual_bus_hub.cpp test_socketcan.cpp
  LIBS carenav::hal LABELS hal)
carenav_test(test_virtual_bus_threaded SOURCES test_virtual_bus_threaded.cpp LIBS carenav::hal LABELS hal)
carenav_test(test_can_tools SOURCES test_can_tools.cpp LIBS carenav::hal LABELS hal)
target_include_directories(test_can_tools PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_compile_definitions(test_can_tools PRIVATE
  CARENAV_CANBUS_EXE="$<TARGET_FILE:carenav-canbus>"
  CARENAV_CANDUMP_EXE="$<TARGET_FILE:carenav-candump>")
add_dependencies(test_can_tools carenav-canbus carenav-candump)
# --- end can-bus ---
# --- CANopen / CiA 402 (cia402) ---
carenav_test(test_cia402
  SOURCES
    test_canopen_codec.cpp
    test_cia402_state_machine.cpp
    test_cia402_client.cpp
    test_drive_emulator.cpp
  LIBS carenav::hal
  LABELS hal)
# Own executable: it links the counting operator new (tests/support).
carenav_test(test_cia402_allocation SOURCES test_cia402_allocation.cpp
  LIBS carenav::hal carenav_test_alloc_hook LABELS hal)
# The executable as a process on carenav-canbus's virtual bus.
carenav_test(test_drive_emulator_app SOURCES test_drive_emulator_app.cpp LIBS carenav::hal LABELS hal)
target_include_directories(test_drive_emulator_app PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_compile_definitions(test_drive_emulator_app PRIVATE
  CARENAV_CANBUS_EXE="$<TARGET_FILE:carenav-canbus>"
  CARENAV_DRIVE_EMULATOR_EXE="$<TARGET_FILE:carenav-drive-emulator>")
add_dependencies(test_drive_emulator_app carenav-canbus carenav-drive-emulator)
# --- end cia402 ---
