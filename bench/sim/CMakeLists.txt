carenav_bench(bench_sim SOURCES bench_sim.cpp LIBS carenav::hal)
