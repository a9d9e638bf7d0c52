# The evaluation programs (DESIGN §2): carenav-eval and its library.
add_library(carenav_eval STATIC
  src/metrics.cpp
  src/scenario.cpp
  src/episode.cpp
  src/suite.cpp
  src/suite_output.cpp
  src/cli.cpp
  # tracking (issue 5)
  src/tracking_dataset.cpp src/tracking_config.cpp src/tracking_eval.cpp src/tracking_output.cpp
  src/tracking_cli.cpp)
add_library(carenav::eval ALIAS carenav_eval)
target_include_directories(carenav_eval PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(carenav_eval PUBLIC cxx_std_20)
find_package(ZLIB REQUIRED)
target_link_libraries(carenav_eval PUBLIC carenav::tracking_metrics PRIVATE ZLIB::ZLIB)  # tracking (issue 5)
target_link_libraries(carenav_eval PUBLIC carenav::rt yaml-cpp
  PRIVATE carenav_warnings nlohmann_json::nlohmann_json opencv_core opencv_imgproc opencv_imgcodecs)

add_executable(carenav-eval app/main.cpp)
target_link_libraries(carenav-eval PRIVATE carenav::eval nlohmann_json::nlohmann_json carenav_warnings)
target_compile_definitions(carenav-eval PRIVATE
  CARENAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  CARENAV_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
