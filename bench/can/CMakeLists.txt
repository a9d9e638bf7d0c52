carenav_bench(bench_can SOURCES bench_can.cpp LIBS carenav::hal)
