# carenav_tracking_metrics: OSPA and CLEAR-MOT for the people tracker's
# evaluation (issue 5, DESIGN §4.5). Offline code (allocates freely).
add_library(carenav_tracking_metrics STATIC ospa.cpp clear_mot.cpp)
add_library(carenav::tracking_metrics ALIAS carenav_tracking_metrics)
target_include_directories(carenav_tracking_metrics PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(carenav_tracking_metrics PUBLIC cxx_std_20)
target_link_libraries(carenav_tracking_metrics PUBLIC carenav::estimation PRIVATE carenav_warnings)

# Its tests live in tests/tracking/ but are declared here, where the target exists.
if(CARENAV_BUILD_TESTS)
  carenav_test(test_tracking_metrics
    SOURCES ${PROJECT_SOURCE_DIR}/tests/tracking/test_tracking_metrics.cpp
    LIBS carenav::tracking_metrics)
endif()
