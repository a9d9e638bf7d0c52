# rt: the only module that knows threads, clocks, queues and scheduling (DESIGN §1).
set(RT_PRIMITIVE_SOURCES
  # --- runtime primitives (clocks, loop, queues, mailboxes, thread settings, histograms) ---
  src/clock.cpp
  src/histogram.cpp
  src/periodic_loop.cpp
  src/thread_settings.cpp
)
set(RT_CONTROLLER_SOURCES
  # --- controller assembly, configuration loading, reports ---
  src/version.cpp
  src/doorbell.cpp
  src/safety_latch.cpp
  src/scheduler.cpp
  src/yaml_reader.cpp
  src/config_loader.cpp
  src/people_tracker_yaml.cpp
  src/controller_config.cpp
  src/perception_config.cpp
  src/stages/sim_devices_stage.cpp
  src/stages/estimation_stage.cpp
  src/stages/planner_stage.cpp
  src/stages/drive_stage.cpp
  src/stages/can_bus_stage.cpp
  src/emulated_drives.cpp
  src/controller.cpp
  src/report.cpp
  src/cli.cpp
  src/service_notifier.cpp
  # --- MCAP run log and replay (issue 4) ---
  src/telemetry/telemetry.cpp
  src/telemetry/log_codec.cpp
  src/telemetry/run_log.cpp
  src/replay.cpp
  # --- real sensors on device threads (issue 3) ---
  src/devices/device_health_snapshot.cpp
  src/devices/sensors_config.cpp
  src/devices/sensors_config_loader.cpp
  src/devices/laser_device.cpp
  src/devices/depth_camera_device.cpp
  src/devices/ir_camera_device.cpp
)
carenav_module(rt
  SOURCES ${RT_PRIMITIVE_SOURCES} ${RT_CONTROLLER_SOURCES}
  PUBLIC_DEPS carenav::core carenav::hal carenav::estimation carenav::planning Threads::Threads Boost::headers
  PRIVATE_DEPS yaml-cpp nlohmann_json::nlohmann_json opencv_core opencv_imgproc opencv_imgcodecs)
target_compile_definitions(carenav_rt PRIVATE CARENAV_VERSION="${PROJECT_VERSION}")
target_link_libraries(carenav_rt PRIVATE PkgConfig::SYSTEMD)
add_executable(carenav app/main.cpp)
target_link_libraries(carenav PRIVATE carenav::rt carenav_warnings)
install(TARGETS carenav RUNTIME DESTINATION bin)
