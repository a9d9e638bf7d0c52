carenav_test(test_planning
  SOURCES
    test_distance_transform.cpp
    test_navigation_function.cpp
    test_astar.cpp
    test_global_planner.cpp
  LIBS carenav::planning
  LABELS planning)
