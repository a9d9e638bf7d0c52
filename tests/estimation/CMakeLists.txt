carenav_test(test_estimation
  SOURCES
    test_wheel_odometry.cpp
    test_pose_estimator.cpp
    test_distance_transform.cpp
    test_obstacle_layer.cpp
    test_estimation_pipeline.cpp
  LIBS carenav::estimation carenav_test_alloc_hook)
add_subdirectory(people)
