carenav_test(test_hal
  SOURCES
    test_map_file.cpp
    test_grid_raycaster.cpp
    test_ziggurat.cpp
    test_laser_model.cpp
    test_contact.cpp
    test_robot_model.cpp
    test_walker.cpp
    test_crowd.cpp
    test_trajectory_csv.cpp
    test_replay.cpp
    test_sim_world.cpp
    test_people_oracle.cpp
    test_ward_map.cpp
  LIBS carenav::hal)

# Own executable: it links the counting operator new (tests/support).
carenav_test(test_hal_allocation SOURCES test_sim_world_allocation.cpp LIBS carenav::hal carenav_test_alloc_hook)

foreach(dir can laser camera log)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
