# The Python module `fvg` (docs/python.md): pybind11 bindings, one file per library, built into
# build/python/fvg (PYTHONPATH=build/python) and installed into ${FVG_PYTHON_INSTALL_DIR}/fvg.

# Debian's pybind11, NumPy and pytest belong to Debian's interpreter; a python3 found earlier on
# PATH (pyenv, conda) usually lacks them. -DPython3_EXECUTABLE=... picks another one.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter the fvg module is built for")
endif()
find_package(Python3 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.10 CONFIG)
if(NOT pybind11_FOUND)
  message(FATAL_ERROR "the Python module needs pybind11 (Debian: pybind11-dev; scripts/install-deps.sh installs "
                      "it), or configure with -DFVG_BUILD_PYTHON=OFF")
endif()

# NO_EXTRAS: no link-time optimisation (it would re-optimise every static library at link time).
pybind11_add_module(fvg_python MODULE NO_EXTRAS
  src/module.cpp src/convert.cpp src/bind_core.cpp src/bind_io.cpp src/bind_silhouette.cpp src/bind_recon.cpp
  src/bind_hull.cpp src/bind_eval.cpp src/bind_sim.cpp src/bind_grasp.cpp src/bind_figures.cpp)
target_link_libraries(fvg_python PRIVATE fvg_app fvg_io fvg_silhouette fvg_recon fvg_hull fvg_eval fvg_sim
                                         fvg_hand fvg_grasp fvg_figures)
# Compile cost (CI builds it cold): the files are compiled in two unity batches (the pybind11, Eigen
# and JSON headers are parsed twice, not eleven times) and at -O1: the bindings are glue, the work
# runs in the libraries (-O3). Both cut the module's build time (see docs/python.md).
set_target_properties(fvg_python PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 6)
# GCC 12 at -O1 warns falsely (-Wmaybe-uninitialized) inside Eigen fixed-size copies.
target_compile_options(fvg_python PRIVATE -O1 -Wno-maybe-uninitialized)
set(FVG_PYTHON_DIR ${CMAKE_BINARY_DIR}/python CACHE INTERNAL "Build-tree folder holding the fvg Python package")
set_target_properties(fvg_python PROPERTIES OUTPUT_NAME _fvg LIBRARY_OUTPUT_DIRECTORY ${FVG_PYTHON_DIR}/fvg)
# The pure-Python part, linked so that edits apply without a rebuild.
file(MAKE_DIRECTORY ${FVG_PYTHON_DIR}/fvg)
file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR}/fvg/__init__.py ${FVG_PYTHON_DIR}/fvg/__init__.py SYMBOLIC)

set(FVG_PYTHON_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/python3/dist-packages CACHE PATH
    "Where `make install` puts the fvg package (relative to the prefix)")
install(TARGETS fvg_python LIBRARY DESTINATION ${FVG_PYTHON_INSTALL_DIR}/fvg)
install(FILES fvg/__init__.py DESTINATION ${FVG_PYTHON_INSTALL_DIR}/fvg)

if(FVG_BUILD_TESTS)
  # The pytest suite (python/tests) on datasets rendered by fvg-render.
  add_test(NAME python.pytest
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set(_pytest_env "PYTHONPATH=${FVG_PYTHON_DIR};FVG_BIN_DIR=${CMAKE_BINARY_DIR}/bin;FVG_SOURCE_DATASETS=${FVG_SOURCE_DATASETS}")
  if(FVG_ASAN)  # the interpreter is not instrumented (scripts/asan.sh)
    list(APPEND _pytest_env ${FVG_SANITIZED_INTERPRETER_ENV})
  endif()
  set_tests_properties(python.pytest PROPERTIES TIMEOUT 600 ENVIRONMENT "${_pytest_env}")
endif()
