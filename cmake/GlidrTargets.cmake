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
  # The module graph for the layering test (tests/layering.py): NAME, its folder and the glidr
  # modules it links.
  set(deps "")
  foreach(dep IN LISTS ARG_DEPS ARG_PRIVATE_DEPS)
    if(dep MATCHES "^glidr_(.+)$")
      list(APPEND deps ${CMAKE_MATCH_1})
    endif()
  endforeach()
  string(REPLACE ";" " " deps "${deps}")
  file(RELATIVE_PATH folder ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
  set_property(GLOBAL APPEND PROPERTY GLIDR_MODULE_GRAPH "${name} ${folder}: ${deps}")
endfunction()
