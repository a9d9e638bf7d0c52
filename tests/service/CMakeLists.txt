# The boot service: sd_notify wrapper, the process as systemd runs it, the unit,
# and the installation. Label `service`.
if(NOT TARGET carenav)
  return()
endif()

carenav_test(test_service_notifier SOURCES test_service_notifier.cpp LIBS carenav::rt LABELS service)

carenav_test(test_service_process SOURCES test_service_process.cpp LIBS carenav::rt LABELS service)
target_include_directories(test_service_process PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_compile_definitions(test_service_process PRIVATE CARENAV_BIN="$<TARGET_FILE:carenav>")
add_dependencies(test_service_process carenav)

carenav_test(test_unit_file SOURCES test_unit_file.cpp LIBS carenav::rt LABELS service)
target_compile_definitions(test_unit_file PRIVATE CARENAV_BIN="$<TARGET_FILE:carenav>")
add_dependencies(test_unit_file carenav)
# The bench units' executables (hal/can), when built: verify needs ExecStart to exist.
foreach(tool carenav-canbus carenav-drive-emulator)
  string(TOUPPER "${tool}" def)
  string(REPLACE "-" "_" def "${def}_BIN")
  if(TARGET ${tool})
    target_compile_definitions(test_unit_file PRIVATE ${def}="$<TARGET_FILE:${tool}>")
    add_dependencies(test_unit_file ${tool})
  else()
    target_compile_definitions(test_unit_file PRIVATE ${def}="")
  endif()
endforeach()

# Installs the whole build, so it needs everything built (ctest after a full build).
add_test(NAME service_install
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR}
                 -DPREFIX=${CMAKE_CURRENT_BINARY_DIR}/install-test -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_install.cmake)
set_tests_properties(service_install PROPERTIES LABELS service TIMEOUT 300)
