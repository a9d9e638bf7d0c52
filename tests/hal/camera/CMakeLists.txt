# hal/camera: sample types, device health, IR pairing, the IR camera on PNG
# sequences, the OpenNI2 Dummy device in an isolated driver repository, and the
# depth → points conversion of estimation.
carenav_test(test_hal_camera
  SOURCES
    test_camera_samples.cpp
    test_device_health.cpp
    test_ir_pairing.cpp
    test_v4l2_ir_camera.cpp
    test_openni2_depth.cpp
    test_depth_points.cpp
  LIBS carenav::hal carenav::estimation opencv_imgcodecs carenav_test_alloc_hook
  LABELS hal)

# Runs in a child process whose LD_LIBRARY_PATH points OpenNI2 at a temporary
# driver repository (test_openni2_depth.cpp); not a test by itself.
add_executable(openni2_dummy_probe openni2_dummy_probe.cpp)
target_link_libraries(openni2_dummy_probe PRIVATE carenav::hal carenav_warnings ${CMAKE_DL_LIBS})
target_include_directories(openni2_dummy_probe PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
add_dependencies(test_hal_camera openni2_dummy_probe)
target_compile_definitions(test_hal_camera PRIVATE
  CARENAV_OPENNI2_PROBE="$<TARGET_FILE:openni2_dummy_probe>")
