carenav_bench(bench_laser SOURCES bench_laser.cpp LIBS carenav::hal)
