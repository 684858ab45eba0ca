# libFuzzer targets, one per file parser (clang only; `make fuzz` configures and runs them).
foreach(parser bin label npy poses calib times ply)
  add_executable(fuzz_${parser} fuzz_parser.cpp)
  target_compile_definitions(fuzz_${parser} PRIVATE GLIDR_FUZZ_PARSER="${parser}")
  target_compile_options(fuzz_${parser} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${parser} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(fuzz_${parser} PRIVATE glidr_data)
  glidr_target_defaults(fuzz_${parser})
endforeach()
