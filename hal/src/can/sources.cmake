# CAN (DESIGN §2 hal/can). Included from hal/CMakeLists.txt; paths relative to hal/.
# --- transport layer: SocketCAN, userspace virtual bus, tools (can-bus) ---
target_sources(carenav_hal PRIVATE
  src/can/io_status.cpp
  src/can/can_frame_util.cpp
  src/can/socketcan_transport.cpp
  src/can/virtual_bus_wire.cpp
  src/can/virtual_bus_transport.cpp
  src/can/virtual_bus_hub.cpp
  src/can/virtual_bus_control.cpp
  src/can/can_transport_factory.cpp)
# The threaded hub runs its own thread.
target_link_libraries(carenav_hal PUBLIC Threads::Threads)
add_executable(carenav-canbus app/carenav_canbus.cpp)
target_link_libraries(carenav-canbus PRIVATE carenav::hal carenav_warnings)
add_executable(carenav-candump app/carenav_candump.cpp)
target_link_libraries(carenav-candump PRIVATE carenav::hal carenav_warnings)
install(TARGETS carenav-canbus carenav-candump RUNTIME DESTINATION bin)
# --- end can-bus ---
# --- CANopen / CiA 402: codec, state machine, client, drive emulator (cia402) ---
target_sources(carenav_hal PRIVATE
  src/can/canopen_codec.cpp
  src/can/cia402_state_machine.cpp
  src/can/cia402_client.cpp
  src/can/object_dictionary.cpp
  src/can/drive_emulator.cpp)
add_executable(carenav-drive-emulator app/carenav_drive_emulator.cpp)
target_link_libraries(carenav-drive-emulator PRIVATE carenav::hal carenav_warnings)
install(TARGETS carenav-drive-emulator RUNTIME DESTINATION bin)
# --- end cia402 ---
