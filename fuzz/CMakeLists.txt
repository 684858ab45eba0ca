# libFuzzer targets, one per file parser (clang only; `make fuzz` configures and runs them), and
# with Torch, the checkpoint reader and its training config.
function(glidr_fuzz_target name source)
  add_executable(fuzz_${name} ${source})
  target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  glidr_target_defaults(fuzz_${name})
endfunction()

foreach(parser bin label npy poses calib times ply pcd bag cloud)
  glidr_fuzz_target(${parser} fuzz_parser.cpp)
  target_compile_definitions(fuzz_${parser} PRIVATE GLIDR_FUZZ_PARSER="${parser}")
  target_link_libraries(fuzz_${parser} PRIVATE glidr_data glidr_ros_io)
endforeach()

if(GLIDR_WITH_TORCH)
  foreach(reader checkpoint config)
    glidr_fuzz_target(${reader} fuzz_checkpoint.cpp)
    target_compile_definitions(fuzz_${reader} PRIVATE GLIDR_FUZZ_CHECKPOINT="${reader}")
    target_link_libraries(fuzz_${reader} PRIVATE glidr_train glidr_model)
  endforeach()
endif()
