# carenav_planning: navigation function, A*, global planner, DWA and its critics
# (DESIGN §4.1, §4.2).

# The planner reads only the estimation module's plain-data headers
# (local_costmap.hpp, world_snapshot.hpp). Until estimation/CMakeLists.txt defines
# carenav::estimation, an INTERFACE target exposes those headers; once the real
# target exists it is used instead, with no change here.
if(TARGET carenav::estimation)
  set(CARENAV_PLANNING_ESTIMATION carenav::estimation)
else()
  add_library(carenav_estimation_headers INTERFACE)
  target_include_directories(carenav_estimation_headers INTERFACE
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/estimation/include>)
  target_link_libraries(carenav_estimation_headers INTERFACE carenav::core)
  set(CARENAV_PLANNING_ESTIMATION carenav_estimation_headers)
endif()

# libccd: exact convex tests of a polygon footprint against obstacle cells.
find_package(PkgConfig REQUIRED)
pkg_check_modules(ccd REQUIRED IMPORTED_TARGET GLOBAL ccd)

carenav_module(planning
  SOURCES
    src/distance_transform.cpp
    src/cost_grid.cpp
    src/navigation_function.cpp
    src/astar.cpp
    src/global_planner.cpp
    src/trajectory_batch.cpp
    src/dynamic_window.cpp
    src/footprint_checker.cpp
    src/critics/critic.cpp
    src/critics/nf_progress_critic.cpp
    src/critics/speed_critic.cpp
    src/critics/heading_critic.cpp
    src/critics/clearance_critic.cpp
    src/critics/oscillation_critic.cpp
    src/critics/moving_obstacle_critic.cpp
    src/critics/collision_probability_critic.cpp
    src/dwa_config.cpp
    src/dwa.cpp
    src/planner_registry.cpp
    src/prediction/intention_model.cpp
    src/prediction/intention_posterior.cpp
    src/prediction/velocity_history.cpp
    src/collision/gaussian_disc.cpp
    src/collision/robot_uncertainty.cpp
    src/collision/people_collision.cpp
    src/collision/static_collision.cpp
  PUBLIC_DEPS carenav::core ${CARENAV_PLANNING_ESTIMATION}
  PRIVATE_DEPS Boost::headers PkgConfig::ccd)

# The disc-mass hot path takes square roots of values ≥ 0 by construction; without
# errno to set, GCC inlines sqrtsd/sqrtpd instead of a checked call (no value
# changes: IEEE square roots are exact-rounded either way).
set_source_files_properties(src/collision/gaussian_disc.cpp src/collision/people_collision.cpp
  PROPERTIES COMPILE_OPTIONS "-fno-math-errno")
