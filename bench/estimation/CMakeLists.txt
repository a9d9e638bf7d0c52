carenav_bench(bench_estimation SOURCES bench_estimation.cpp LIBS carenav::estimation)
