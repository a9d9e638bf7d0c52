# Microbenchmarks of the runtime primitives (Google Benchmark).
carenav_bench(bench_rt_primitives SOURCES bench_rt_primitives.cpp LIBS carenav::rt)

# carenav-latency: wake-up latency and compute time of a real PeriodicLoop
# (a plain program: it measures real time, which Google Benchmark would not).
add_executable(carenav-latency latency_main.cpp)
target_link_libraries(carenav-latency PRIVATE carenav::rt nlohmann_json::nlohmann_json carenav_warnings)
