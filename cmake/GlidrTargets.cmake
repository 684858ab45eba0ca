# Per-target settings shared by every glidr target: warnings (errors in CI) and include root.
function(glidr_target_defaults target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
  if(GLIDR_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

# glidr_library(NAME SOURCES ... [DEPS ...]) makes target glidr_NAME with includes by module path
# (#include "data/npy.hpp") from src/.
function(glidr_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(glidr_${name} STATIC ${ARG_SOURCES})
  target_include_directories(glidr_${name} PUBLIC ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(glidr_${name} PUBLIC ${ARG_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  glidr_target_defaults(glidr_${name})
endfunction()
