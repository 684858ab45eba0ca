# The glidr command: thin front ends over the libraries.
find_package(CLI11 REQUIRED)
add_executable(glidr main.cpp cmd_info.cpp cmd_project.cpp cmd_convert.cpp cmd_bench.cpp cmd_simulate.cpp image_options.cpp)
target_link_libraries(glidr PRIVATE glidr_data glidr_sim CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_definitions(glidr PRIVATE GLIDR_DEFAULT_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
glidr_target_defaults(glidr)
