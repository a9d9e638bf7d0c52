# The evaluation programs (DESIGN §2): carenav-eval and its library.
find_package(ZLIB REQUIRED)  # tracking-sim writes and tracking reads scans.csv.gz
add_library(carenav_eval STATIC
  src/metrics.cpp
  src/scenario.cpp
  src/episode.cpp
  src/suite.cpp
  src/suite_output.cpp
  src/plot_canvas.cpp
  src/explain.cpp src/explain_frames.cpp src/explain_cli.cpp
  src/hindsight.cpp src/hindsight_cli.cpp
  src/cli.cpp
  src/motion.cpp
  src/motion_kstudy.cpp
  src/motion_output.cpp
  src/motion_cli.cpp
  src/tracking_sim.cpp
  src/tracking_sim_cli.cpp
  src/tracking_dataset.cpp src/tracking_config.cpp src/tracking_eval.cpp src/tracking_output.cpp
  src/tracking_cli.cpp
  src/train_legs.cpp)
add_library(carenav::eval ALIAS carenav_eval)
target_include_directories(carenav_eval PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(carenav_eval PUBLIC cxx_std_20)
target_link_libraries(carenav_eval PUBLIC carenav::rt carenav::tracking_metrics yaml-cpp
  PRIVATE carenav_warnings nlohmann_json::nlohmann_json opencv_core opencv_imgproc opencv_imgcodecs opencv_ml ZLIB::ZLIB)

add_executable(carenav-eval app/main.cpp)
target_link_libraries(carenav-eval PRIVATE carenav::eval nlohmann_json::nlohmann_json carenav_warnings)
target_compile_definitions(carenav-eval PRIVATE
  CARENAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  CARENAV_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
