# carenav_estimation: localisation (odometry + pose fusion), obstacles (laser
# costmap with an exact distance field), the estimation pipeline (DESIGN §4.7).
carenav_module(estimation
  SOURCES
    src/localisation/wheel_odometry.cpp
    src/localisation/pose_estimator.cpp
    src/obstacles/distance_transform.cpp
    src/obstacles/obstacle_layer.cpp
    src/obstacles/depth_points.cpp
    src/estimation_pipeline.cpp
  PUBLIC_DEPS carenav::core)
