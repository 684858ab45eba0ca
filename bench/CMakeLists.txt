# Google Benchmark targets, one per module, over the workloads of bench/figures that `glidr bench`
# times too (bench_model also holds the GUDHI baseline, which the shipped binary does not link).
function(glidr_bench name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(bench_${name} ${ARG_SOURCES} bench_main.cpp)
  target_link_libraries(bench_${name} PRIVATE ${ARG_DEPS} glidr_bench_figures benchmark::benchmark)
  glidr_target_defaults(bench_${name})
endfunction()

glidr_bench(data SOURCES bench_data.cpp DEPS glidr_data)
glidr_bench(pairs SOURCES bench_pairs.cpp DEPS glidr_pairs)
glidr_bench(sim SOURCES bench_sim.cpp DEPS glidr_sim)
glidr_bench(odometry SOURCES bench_odometry.cpp DEPS glidr_odometry)
glidr_bench(metrics SOURCES bench_metrics.cpp DEPS glidr_metrics glidr_data)
if(GLIDR_WITH_TORCH)
  glidr_bench(model SOURCES bench_model.cpp DEPS glidr_bench_model)
  target_include_directories(bench_model PRIVATE ${PROJECT_SOURCE_DIR}/tests)  # the GUDHI oracle
  target_precompile_headers(bench_model PRIVATE <torch/torch.h>)
endif()
