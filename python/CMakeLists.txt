# The glidr Python module (pybind11): built whenever Python 3 with NumPy and pybind11 are found,
# usable from the build tree (PYTHONPATH=build/python) and installed by `cmake --install` into the
# interpreter's site-packages. Debian's interpreter is preferred over one earlier in PATH (pyenv,
# a venv), since setup.sh installs NumPy and pytest for it.
if(NOT Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module NumPy)
find_package(pybind11 CONFIG QUIET)
if(NOT Python3_FOUND OR NOT pybind11_FOUND)
  message(STATUS "glidr: no Python module (needs python3-dev, python3-numpy, pybind11-dev)")
  return()
endif()

pybind11_add_module(_glidr MODULE NO_EXTRAS src/module.cpp src/arrays.cpp src/io.cpp src/augment.cpp src/odometry.cpp src/metrics.cpp)
target_link_libraries(_glidr PRIVATE glidr_augment glidr_odometry glidr_metrics glidr_topo glidr_data)
glidr_target_defaults(_glidr)
set_target_properties(_glidr PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/glidr)
foreach(file __init__.py __init__.pyi)
  configure_file(glidr/${file} ${CMAKE_CURRENT_BINARY_DIR}/glidr/${file} COPYONLY)
endforeach()
file(TOUCH ${CMAKE_CURRENT_BINARY_DIR}/glidr/py.typed)

# glidr bench times the module against the library (py_augment_overhead_ms).
if(TARGET glidr_bench_model)
  target_compile_definitions(glidr_bench_model PRIVATE GLIDR_PYTHON="${Python3_EXECUTABLE}" GLIDR_PYTHON_PATH="${CMAKE_CURRENT_BINARY_DIR}")
endif()

install(TARGETS _glidr LIBRARY DESTINATION ${Python3_SITEARCH}/glidr)
install(FILES glidr/__init__.py glidr/__init__.pyi ${CMAKE_CURRENT_BINARY_DIR}/glidr/py.typed DESTINATION ${Python3_SITEARCH}/glidr)

if(GLIDR_BUILD_TESTS)
  add_test(NAME Python.pytest COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(Python.pytest PROPERTIES ENVIRONMENT
    "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR};GLIDR_BINARY=$<TARGET_FILE:glidr>;GLIDR_SHARED=${PROJECT_SOURCE_DIR}/../shared")
endif()
