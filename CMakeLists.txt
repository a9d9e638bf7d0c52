cmake_minimum_required(VERSION 3.25)
project(carenav VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(CARENAV_BUILD_TESTS "Build the GoogleTest suites" ON)
option(CARENAV_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(CARENAV_BUILD_FUZZ "Build the libFuzzer targets (clang; the fuzz preset)" OFF)

include(cmake/Warnings.cmake)
include(cmake/Systemd.cmake)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs ml)  # ml: the leg classifier's random forest
find_package(yaml-cpp REQUIRED)
find_package(Boost 1.74 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)

# Modules, bottom of DESIGN §2's table first.
add_subdirectory(core)
add_subdirectory(hal)
add_subdirectory(estimation)
add_subdirectory(planning)
add_subdirectory(rt)
include(cmake/Install.cmake)

if(CARENAV_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(CARENAV_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
include(cmake/Packaging.cmake)
