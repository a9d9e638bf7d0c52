# carenav_estimation: localisation (odometry + pose fusion), obstacles (laser
# costmap with an exact distance field), the estimation pipeline (DESIGN §4.7),
# people (laser leg detector, clusters, GM-PHD tracker and baselines, §4.5).
carenav_module(estimation
  SOURCES
    src/localisation/wheel_odometry.cpp
    src/localisation/pose_estimator.cpp
    src/obstacles/distance_transform.cpp
    src/obstacles/obstacle_layer.cpp
    src/obstacles/depth_points.cpp
    src/estimation_pipeline.cpp
    src/people/scan_points.cpp
    src/people/leg_features.cpp
    src/people/leg_forest.cpp
    src/people/leg_detector.cpp
    src/people/static_structure.cpp
    src/people/cluster_extractor.cpp
    src/people/gm_phd_filter.cpp
    src/people/hungarian.cpp
    src/people/nn_kalman_tracker.cpp
    src/people/people_tracker.cpp
  PUBLIC_DEPS carenav::core
  PRIVATE_DEPS opencv_core opencv_imgproc opencv_ml)
