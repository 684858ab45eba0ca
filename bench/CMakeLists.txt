# Google Benchmark targets, one per module; `glidr bench` reports the headline figures.
function(glidr_bench name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(bench_${name} ${ARG_SOURCES} bench_main.cpp)
  target_link_libraries(bench_${name} PRIVATE ${ARG_DEPS} benchmark::benchmark)
  target_compile_definitions(bench_${name} PRIVATE GLIDR_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
  glidr_target_defaults(bench_${name})
endfunction()

glidr_bench(data SOURCES bench_data.cpp DEPS glidr_data)
glidr_bench(pairs SOURCES bench_pairs.cpp DEPS glidr_pairs)
glidr_bench(odometry SOURCES bench_odometry.cpp DEPS glidr_odometry)
glidr_bench(metrics SOURCES bench_metrics.cpp DEPS glidr_metrics glidr_data)
