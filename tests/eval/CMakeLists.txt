# The evaluation programs live in bench/ (built with CARENAV_BUILD_BENCH).
if(NOT CARENAV_BUILD_BENCH)
  return()
endif()
carenav_test(test_eval_metrics SOURCES test_metrics.cpp LIBS carenav::eval LABELS eval)
carenav_test(test_eval_scenario SOURCES test_scenario.cpp LIBS carenav::eval LABELS eval)
carenav_test(test_eval_suite SOURCES test_suite.cpp LIBS carenav::eval nlohmann_json::nlohmann_json LABELS eval)
target_compile_definitions(test_eval_suite PRIVATE CARENAV_EVAL_BIN="$<TARGET_FILE:carenav-eval>")
add_dependencies(test_eval_suite carenav-eval)
