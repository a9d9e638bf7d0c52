carenav_test(test_planning
  SOURCES
    test_distance_transform.cpp
    test_navigation_function.cpp
    test_astar.cpp
    test_global_planner.cpp
    test_footprint_checker.cpp
    test_critics.cpp
    test_moving_obstacle_critic.cpp
    test_planner_registry.cpp
    test_dwa.cpp
    test_planner_config.cpp
  LIBS carenav::planning
  LABELS planning)

# Own executable: it links the counting operator new (tests/support).
carenav_test(test_planning_no_alloc
  SOURCES test_planning_no_alloc.cpp
  LIBS carenav::planning carenav_test_alloc_hook
  LABELS planning)
