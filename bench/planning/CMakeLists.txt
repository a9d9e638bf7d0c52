carenav_bench(bench_planning
  SOURCES bench_planning.cpp
  LIBS carenav::planning)
# Shares the hand-made maps of the planning tests.
target_include_directories(bench_planning PRIVATE ${PROJECT_SOURCE_DIR}/tests/planning)

carenav_bench(bench_collision_probability
  SOURCES bench_collision_probability.cpp
  LIBS carenav::planning)
