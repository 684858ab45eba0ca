# glidr_bench_figures: the workloads behind every performance figure, shared by `glidr bench` and
# the Google Benchmark targets (bench/). glidr_bench_model adds the Torch-linked ones.
glidr_library(bench_figures SOURCES workloads.cpp DEPS glidr_data glidr_pairs glidr_sim glidr_odometry nlohmann_json::nlohmann_json)
target_include_directories(glidr_bench_figures PUBLIC ${PROJECT_SOURCE_DIR})  # "bench/figures/..."
target_compile_definitions(glidr_bench_figures PRIVATE GLIDR_DEFAULT_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
if(GLIDR_WITH_TORCH)
  glidr_library(bench_model SOURCES model_workloads.cpp python_overhead.cpp ddp_scaling.cpp ros_latency.cpp DEPS glidr_bench_figures glidr_model glidr_augment glidr_metrics glidr_topo
                glidr_ros_io
                PRIVATE_DEPS ${BLAS_LIBRARIES})
  target_precompile_headers(glidr_bench_model PRIVATE <torch/torch.h>)
endif()
