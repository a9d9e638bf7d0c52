carenav_bench(bench_estimation SOURCES bench_estimation.cpp LIBS carenav::estimation)
carenav_bench(bench_people SOURCES bench_people.cpp LIBS carenav::estimation carenav::hal)
target_include_directories(bench_people PRIVATE ${PROJECT_SOURCE_DIR}/tests/estimation/people)  # synthetic_scan.hpp
target_compile_definitions(bench_people PRIVATE CARENAV_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")  # the real recording
