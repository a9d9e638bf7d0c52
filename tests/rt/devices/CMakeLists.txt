# rt/devices: the real sensors' device classes and the `sensors:` configuration.
# The laser against carenav-laser-emulator processes, the IR camera on PNG
# sequences, the depth camera on OpenNI2's Dummy device in a child process.
carenav_test(test_rt_devices
  SOURCES test_sensors_config.cpp test_laser_device.cpp test_ir_camera_device.cpp test_depth_camera_device.cpp
  LIBS carenav::rt yaml-cpp opencv_core opencv_imgcodecs
  LABELS rt)
target_include_directories(test_rt_devices PRIVATE ${CMAKE_SOURCE_DIR}/rt/src ${PROJECT_SOURCE_DIR}/tests/support)
target_compile_definitions(test_rt_devices PRIVATE
  CARENAV_LASER_EMULATOR="$<TARGET_FILE:carenav-laser-emulator>"
  CARENAV_DEPTH_DEVICE_PROBE="$<TARGET_FILE:depth_device_probe>")
add_dependencies(test_rt_devices carenav-laser-emulator depth_device_probe)

# Own executable: it links the counting operator new (tests/support).
carenav_test(test_rt_devices_allocation
  SOURCES test_laser_device_allocation.cpp
  LIBS carenav::rt carenav_test_alloc_hook
  LABELS rt)
target_compile_definitions(test_rt_devices_allocation PRIVATE
  CARENAV_LASER_EMULATOR="$<TARGET_FILE:carenav-laser-emulator>")
add_dependencies(test_rt_devices_allocation carenav-laser-emulator)

# Runs in a child process with LD_LIBRARY_PATH set (test_depth_camera_device.cpp); not a test by itself.
add_executable(depth_device_probe depth_device_probe.cpp)
target_link_libraries(depth_device_probe PRIVATE carenav::rt carenav_test_alloc_hook carenav_warnings ${CMAKE_DL_LIBS})
