# libFuzzer targets (preset `fuzz`: clang, CARENAV_BUILD_FUZZ=ON, the libraries
# built with -fsanitize=fuzzer-no-link,address,undefined). scripts/run-fuzz.sh
# builds the `carenav_fuzz` target and runs each target listed in
# fuzz_targets.txt. A new fuzz_*.cpp needs its own line below (explicit list, so a
# stray file cannot silently change what runs).
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "CARENAV_BUILD_FUZZ needs clang++ (libFuzzer): use the `fuzz` preset")
endif()

function(carenav_fuzz name)
  cmake_parse_arguments(F "" "" "LIBS" ${ARGN})
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${F_LIBS} carenav_warnings)
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_compile_definitions(${name} PRIVATE CARENAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  set_property(GLOBAL APPEND PROPERTY CARENAV_FUZZ_TARGETS ${name})
endfunction()

carenav_fuzz(fuzz_scip LIBS carenav::hal)             # SCIP 2.0 decoder, stream parser, session, device model
carenav_fuzz(fuzz_config_loader LIBS carenav::rt)     # the controller's YAML configuration loader
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_canopen.cpp)
  carenav_fuzz(fuzz_canopen LIBS carenav::hal)        # CANopen codec (from the CAN work)
endif()

get_property(carenav_fuzz_targets GLOBAL PROPERTY CARENAV_FUZZ_TARGETS)
add_custom_target(carenav_fuzz DEPENDS ${carenav_fuzz_targets})
# name<TAB>path per line, read by scripts/run-fuzz.sh.
set(lines "")
foreach(t ${carenav_fuzz_targets})
  string(APPEND lines "${t}\t$<TARGET_FILE:${t}>\n")
endforeach()
file(GENERATE OUTPUT ${CMAKE_BINARY_DIR}/fuzz_targets.txt CONTENT "${lines}")
