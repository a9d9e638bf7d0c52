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
    test_collision_probability_critic.cpp
    test_collision_probability_early_exit.cpp
    test_velocity_history.cpp
  LIBS carenav::planning
  LABELS planning)

# Own executable: it links the counting operator new (tests/support).
carenav_test(test_planning_no_alloc
  SOURCES test_planning_no_alloc.cpp
  LIBS carenav::planning carenav_test_alloc_hook
  LABELS planning)

# The uncertainty models of the probabilistic planner (DESIGN §4.3–4.4); the Monte
# Carlo reference makes this one a few seconds long, so it is its own executable.
carenav_test(test_planning_uncertainty
  SOURCES test_intention_model.cpp test_intention_posterior.cpp test_gaussian_disc.cpp test_people_collision.cpp
  LIBS carenav::planning
  LABELS planning)
