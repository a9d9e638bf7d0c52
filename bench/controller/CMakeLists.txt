carenav_bench(bench_controller SOURCES bench_controller.cpp LIBS carenav::rt)
