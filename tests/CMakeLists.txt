include(GoogleTest)

# The counting operator new shared by every no-allocation test (an object library,
# so the replacement is always linked in).
add_library(carenav_test_alloc_hook OBJECT support/allocation_counter.cpp)
target_include_directories(carenav_test_alloc_hook PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(carenav_test_alloc_hook PRIVATE carenav_warnings)

# carenav_test(<name> SOURCES <files> LIBS <targets> [LABELS <l>] [SERIAL]) — one
# GoogleTest executable. SERIAL: its cases run alone (real-time, process-level tests
# that a parallel ctest would starve of CPU).
function(carenav_test name)
  cmake_parse_arguments(T "SERIAL" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main carenav_warnings)
  target_compile_definitions(${name} PRIVATE
    CARENAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    CARENAV_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
  set(serial FALSE)
  if(T_SERIAL)
    set(serial TRUE)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "${T_LABELS}" RUN_SERIAL ${serial})
endfunction()

foreach(dir core rt hal estimation planning integration hil service eval)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()

# libFuzzer targets (preset `fuzz`, scripts/run-fuzz.sh).
if(CARENAV_BUILD_FUZZ)
  add_subdirectory(fuzz)
endif()
