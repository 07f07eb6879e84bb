# The Snakemake workflow (workflows/) on its small config, run by pytest (workflows/tests): it
# calls the apps and, for perturb and report, the Python module.
if(NOT FVG_BUILD_PYTHON)
  message(FATAL_ERROR "the workflow test needs the Python module (-DFVG_BUILD_PYTHON=ON) or -DFVG_BUILD_TESTS=OFF")
endif()
find_program(FVG_SNAKEMAKE snakemake)
if(NOT FVG_SNAKEMAKE)
  message(FATAL_ERROR "the workflow test needs snakemake (Debian: snakemake; scripts/install-deps.sh installs it)")
endif()
add_test(NAME workflow.small
         COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/workflows/tests)
set(_workflow_env "FVG_BIN_DIR=${CMAKE_BINARY_DIR}/bin;FVG_PYTHON_DIR=${FVG_PYTHON_DIR};FVG_SNAKEMAKE=${FVG_SNAKEMAKE}")
if(FVG_ASAN)
  # The interpreters that load the module are not instrumented: the sanitizer runtimes are
  # preloaded, and leaks are not checked (CPython and Snakemake keep objects alive at exit).
  list(APPEND _workflow_env "LD_PRELOAD=${FVG_SANITIZER_PRELOAD}"
       "ASAN_OPTIONS=halt_on_error=1:abort_on_error=1:detect_leaks=0:detect_stack_use_after_return=0")
endif()
set_tests_properties(workflow.small PROPERTIES TIMEOUT 600 ENVIRONMENT "${_workflow_env}")
