# hal: device drivers and their simulated twins (DESIGN §2). For now: map files
# and the simulator.
carenav_module(hal
  SOURCES
    src/map/map_file.cpp
    src/sim/contact.cpp
    src/sim/grid_raycaster.cpp
    src/sim/laser_model.cpp
    src/sim/person.cpp
    src/sim/replay.cpp
    src/sim/robot_model.cpp
    src/sim/sim_world.cpp
    src/sim/trajectory_csv.cpp
    src/sim/walker.cpp
    src/sim/world_config.cpp
    src/sim/ziggurat.cpp
  PUBLIC_DEPS carenav::core ${OpenCV_LIBS}
  PRIVATE_DEPS yaml-cpp)
