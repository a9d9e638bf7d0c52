carenav_bench(bench_can SOURCES bench_can.cpp LIBS carenav::hal)

# carenav-can-latency: SYNC jitter and command → RPDO round trip of the production
# CAN path (CanBusStage on a 100 Hz PeriodicLoop, emulated drives, threaded virtual
# bus) on real threads and CLOCK_MONOTONIC. A plain program: it measures real time.
add_executable(carenav-can-latency can_latency_main.cpp)
target_link_libraries(carenav-can-latency PRIVATE carenav::rt nlohmann_json::nlohmann_json carenav_warnings)
if(CARENAV_BUILD_TESTS)
  # Smoke run: the program runs and prints both sections (no timing asserted).
  add_test(NAME bench_can_latency_smoke COMMAND carenav-can-latency --seconds 2)
  set_tests_properties(bench_can_latency_smoke PROPERTIES
    LABELS bench-smoke
    TIMEOUT 120
    PASS_REGULAR_EXPRESSION "1\\. SYNC period jitter.*SYNC interval.*2\\. Command -> RPDO round trip.*command published -> RPDO1 seen"
    FAIL_REGULAR_EXPRESSION "FAILED")
endif()
