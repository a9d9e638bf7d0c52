carenav_test(test_estimation
  SOURCES
    test_wheel_odometry.cpp
    test_pose_estimator.cpp
  LIBS carenav::estimation)
