# hal/camera: OpenNI2 depth cameras and the V4L2 IR camera (included from
# hal/CMakeLists.txt, so paths are relative to hal/).
find_path(CARENAV_OPENNI2_INCLUDE_DIR OpenNI.h PATH_SUFFIXES openni2)
find_library(CARENAV_OPENNI2_LIBRARY OpenNI2)
if(NOT CARENAV_OPENNI2_INCLUDE_DIR OR NOT CARENAV_OPENNI2_LIBRARY)
  message(FATAL_ERROR "hal/camera needs OpenNI2 (Debian: apt-get install libopenni2-dev)")
endif()

target_sources(carenav_hal PRIVATE
  src/camera/host_clock.cpp
  src/camera/ir_pairing.cpp
  src/camera/openni2_depth.cpp
  src/camera/v4l2_ir_camera.cpp)
# OpenNI2's headers are not warning-clean: include them as system headers.
target_include_directories(carenav_hal SYSTEM PRIVATE ${CARENAV_OPENNI2_INCLUDE_DIR})
# The top-level find_package(OpenCV) lists no videoio, but OpenCV's package
# defines every module's imported target, so link it by name.
target_link_libraries(carenav_hal PRIVATE ${CARENAV_OPENNI2_LIBRARY} opencv_videoio)
