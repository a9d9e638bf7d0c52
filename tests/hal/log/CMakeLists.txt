# hal/log: MCAP writer/reader, Foxglove schemas and messages, and the independent
# check of our files with Foxglove's own readers (tools/mcap-validate, node).
carenav_test(test_hal_log
  SOURCES test_mcap.cpp test_foxglove.cpp
  LIBS carenav::hal nlohmann_json::nlohmann_json
  LABELS hal)
carenav_test(test_hal_log_allocation
  SOURCES test_mcap_allocation.cpp
  LIBS carenav::hal carenav_test_alloc_hook
  LABELS hal)

add_executable(mcap_fixture mcap_fixture.cpp)
target_link_libraries(mcap_fixture PRIVATE carenav::hal nlohmann_json::nlohmann_json carenav_warnings)
set(_mcap_dir ${CMAKE_CURRENT_BINARY_DIR}/mcap_files)
add_test(NAME hal.log.mcap_fixture COMMAND mcap_fixture ${_mcap_dir})
set_tests_properties(hal.log.mcap_fixture PROPERTIES FIXTURES_SETUP carenav_mcap_files LABELS hal)

# The validator needs node and tools/mcap-validate/node_modules (scripts/setup.sh
# installs both); without them these tests fail and say so, they do not skip.
find_program(CARENAV_NODE node)
set(_validate ${PROJECT_SOURCE_DIR}/tools/mcap-validate/validate.mjs)
if(CARENAV_NODE)
  set(_node ${CARENAV_NODE})
else()
  set(_node sh -c "echo 'node not found: run scripts/setup.sh' >&2; exit 1" --)
endif()
foreach(c zstd none)
  add_test(NAME hal.log.mcap_node_validate_${c}
           COMMAND ${_node} ${_validate} ${_mcap_dir}/log_${c}.mcap ${_mcap_dir}/log_${c}.expected.json)
  set_tests_properties(hal.log.mcap_node_validate_${c} PROPERTIES
    FIXTURES_REQUIRED carenav_mcap_files LABELS hal TIMEOUT 120 PASS_REGULAR_EXPRESSION "mcap-validate: .*: OK")
endforeach()
# The validator must be able to fail: a flipped chunk byte and a wrong expected count.
add_test(NAME hal.log.mcap_node_validate_rejects_flipped_byte
         COMMAND ${_node} ${_validate} ${_mcap_dir}/flipped.mcap ${_mcap_dir}/log_none.expected.json)
add_test(NAME hal.log.mcap_node_validate_rejects_wrong_count
         COMMAND ${_node} ${_validate} ${_mcap_dir}/log_none.mcap ${_mcap_dir}/wrong_count.expected.json)
set_tests_properties(hal.log.mcap_node_validate_rejects_flipped_byte PROPERTIES
  FIXTURES_REQUIRED carenav_mcap_files LABELS hal TIMEOUT 120 PASS_REGULAR_EXPRESSION "chunk at [0-9]+: CRC mismatch")
set_tests_properties(hal.log.mcap_node_validate_rejects_wrong_count PROPERTIES
  FIXTURES_REQUIRED carenav_mcap_files LABELS hal TIMEOUT 120
  PASS_REGULAR_EXPRESSION "/scan: [0-9]+ messages, expected [0-9]+")

# carenav-mcap-check: clean files pass, the flipped chunk byte is reported with its offset.
add_test(NAME hal.log.mcap_check_clean
         COMMAND carenav-mcap-check ${_mcap_dir}/log_zstd.mcap ${_mcap_dir}/log_none.mcap)
add_test(NAME hal.log.mcap_check_flipped COMMAND carenav-mcap-check ${_mcap_dir}/flipped.mcap)
set_tests_properties(hal.log.mcap_check_clean PROPERTIES
  FIXTURES_REQUIRED carenav_mcap_files LABELS hal PASS_REGULAR_EXPRESSION "OK \\(data CRC verified")
set_tests_properties(hal.log.mcap_check_flipped PROPERTIES
  FIXTURES_REQUIRED carenav_mcap_files LABELS hal WILL_FAIL TRUE)
add_test(NAME hal.log.mcap_check_flipped_says_where COMMAND carenav-mcap-check ${_mcap_dir}/flipped.mcap)
set_tests_properties(hal.log.mcap_check_flipped_says_where PROPERTIES
  FIXTURES_REQUIRED carenav_mcap_files LABELS hal
  PASS_REGULAR_EXPRESSION "flipped.mcap: offset [0-9]+: Chunk CRC mismatch")
