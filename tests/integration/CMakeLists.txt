# The controller assembly is needed for these; skip while it is not built.
if(NOT TARGET carenav)
  return()
endif()
set(CARENAV_IT_LIBS carenav::rt)
carenav_test(test_navigation SOURCES test_navigation.cpp LIBS ${CARENAV_IT_LIBS} LABELS integration)
carenav_test(test_determinism SOURCES test_determinism.cpp LIBS ${CARENAV_IT_LIBS} LABELS integration)
carenav_test(test_allocation SOURCES test_allocation.cpp LIBS ${CARENAV_IT_LIBS} carenav_test_alloc_hook LABELS integration)
carenav_test(test_config_errors SOURCES test_config_errors.cpp LIBS ${CARENAV_IT_LIBS} LABELS integration)
carenav_test(test_cli SOURCES test_cli.cpp LIBS ${CARENAV_IT_LIBS} nlohmann_json::nlohmann_json LABELS integration)
target_compile_definitions(test_cli PRIVATE CARENAV_BIN="$<TARGET_FILE:carenav>")
add_dependencies(test_cli carenav)
carenav_test(test_realtime SOURCES test_realtime.cpp LIBS ${CARENAV_IT_LIBS} LABELS stress)
carenav_test(test_log_replay SOURCES test_log_replay.cpp LIBS ${CARENAV_IT_LIBS} LABELS integration)
carenav_test(test_drives SOURCES test_drives.cpp LIBS ${CARENAV_IT_LIBS} LABELS integration)

# --log + the independent validator (tools/mcap-validate: Foxglove's indexed and
# stream readers, CRCs recomputed), carenav-mcap-check and --replay, on a short
# --fast run; the run's summary JSON holds the expected channels and counts.
set(_run ${CMAKE_CURRENT_BINARY_DIR}/log_run)
add_test(NAME integration.log.record
         COMMAND ${CMAKE_COMMAND} -E env sh -c
                 "mkdir -p '${_run}' && '$<TARGET_FILE:carenav>' --config '${PROJECT_SOURCE_DIR}/config/sim.yaml' --fast --duration 5 --quiet --log '${_run}/run.mcap' --summary '${_run}/run.json'; test -s '${_run}/run.mcap' && test -s '${_run}/run.json'")
set_tests_properties(integration.log.record PROPERTIES FIXTURES_SETUP carenav_run_log LABELS integration TIMEOUT 300)
find_program(CARENAV_NODE node)
if(CARENAV_NODE)
  set(_node ${CARENAV_NODE})
else()
  set(_node sh -c "echo 'node not found: run scripts/setup.sh' >&2; exit 1" --)
endif()
add_test(NAME integration.log.node_validate
         COMMAND ${_node} ${PROJECT_SOURCE_DIR}/tools/mcap-validate/validate.mjs ${_run}/run.mcap ${_run}/run.json)
set_tests_properties(integration.log.node_validate PROPERTIES
  FIXTURES_REQUIRED carenav_run_log LABELS integration TIMEOUT 120 PASS_REGULAR_EXPRESSION "mcap-validate: .*: OK")
add_test(NAME integration.log.mcap_check COMMAND carenav-mcap-check ${_run}/run.mcap)
set_tests_properties(integration.log.mcap_check PROPERTIES
  FIXTURES_REQUIRED carenav_run_log LABELS integration PASS_REGULAR_EXPRESSION "OK \\(data CRC verified")
add_test(NAME integration.log.replay COMMAND carenav --replay ${_run}/run.mcap)
set_tests_properties(integration.log.replay PROPERTIES
  FIXTURES_REQUIRED carenav_run_log LABELS integration TIMEOUT 300 PASS_REGULAR_EXPRESSION "replay: [0-9]+ commands, identical")
carenav_test(test_moving_obstacles SOURCES test_moving_obstacles.cpp LIBS ${CARENAV_IT_LIBS} LABELS integration)
carenav_test(test_people_tracking SOURCES test_people_tracking.cpp LIBS ${CARENAV_IT_LIBS} LABELS integration)
