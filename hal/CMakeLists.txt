# hal: device drivers and their simulated twins (DESIGN §2): map files, the
# simulator, CAN (can/), the laser (laser/), cameras (camera/) and log files (log/).
# Each device folder adds its sources and executables in its own sources.cmake.
carenav_module(hal
  SOURCES
    src/map/map_file.cpp
    src/sim/contact.cpp
    src/sim/crowd.cpp
    src/sim/grid_raycaster.cpp
    src/sim/laser_model.cpp
    src/sim/person.cpp
    src/sim/people_oracle.cpp
    src/sim/replay.cpp
    src/sim/robot_model.cpp
    src/sim/sim_world.cpp
    src/sim/trajectory_csv.cpp
    src/sim/walker.cpp
    src/sim/world_config.cpp
    src/sim/ziggurat.cpp
  PUBLIC_DEPS carenav::core ${OpenCV_LIBS}
  PRIVATE_DEPS yaml-cpp)

foreach(part can laser camera log)
  include(src/${part}/sources.cmake OPTIONAL)
endforeach()
